#pragma once
// The one image loader: image files (anything OpenCV decodes: PNG, JPEG, ...) into 8-bit RGBA
// (image/image.h).
#include <string>

#include "image/image.h"

namespace focustune::io {

// Error(Io) when the file is missing or unreadable, Error(Format) when it does not decode or has
// zero size; the message names the file.
image::RgbaImage load_image(const std::string& path);
// Error as load_image when the file would not load; cheaper than loading it (mapping checks every
// frame before the fill, so a bad one is reported in seconds, not when the fill reaches it).
void check_image_decodes(const std::string& path);

}  // namespace focustune::io
