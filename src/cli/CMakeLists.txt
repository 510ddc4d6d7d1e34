# The focustune command, one file per subcommand.
find_package(CLI11 CONFIG QUIET)
set(cli11 "")
if(TARGET CLI11::CLI11)
  set(cli11 CLI11::CLI11)
endif()
focustune_layer(cli KIND EXECUTABLE TARGET focustune_cli
  DEPENDS backbone common eval gpu image io jobs localize map mapping nn pose scene selfcheck storage weights
  PRIVATE_LIBRARIES ${cli11})
set_target_properties(focustune_cli PROPERTIES OUTPUT_NAME focustune RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
