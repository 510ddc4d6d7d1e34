# shellcheck shell=bash
# Sourced by tools/bench_redkitchen.sh and tools/gpu_check.sh: the `map` flags of each named
# budget, written once (what each budget is and why: tools/bench_redkitchen.sh's header).
# budget_map_args BUDGET prints them; an unknown budget prints nothing and returns 2.
budget_map_args() {
  case "$1" in
    reference) echo "--height 480 --buffer 800000 --samples-per-image 1024 --batch 5120 --epochs 16 --radius 5" ;;
    paper)     echo "--height 480 --buffer 8000000 --samples-per-image 1024 --batch 5120 --epochs 16 --radius 5" ;;
    fast)      echo "--height 480 --radius 5 --buffer 200000 --samples-per-image 340 --batch 1024 --epochs 60 --head-width 128 --max-lr 0.0025 --query-hypotheses 1024 --query-threshold 30" ;;
    quick)     echo "--height 480 --radius 5 --buffer 200000 --samples-per-image 1024 --batch 1024 --epochs 20 --head-width 128 --max-lr 0.0025" ;;
    ci)        echo "${FOCUSTUNE_CI_MAP_ARGS:-"--height 240 --radius 2.5 --buffer 200000 --samples-per-image 1024 --batch 1024 --epochs 5 --head-width 128"}" ;;
    *) return 2 ;;
  esac
}
