#pragma once
// `map --debug-dir`: the pictures of the buffer fill and of the training
// (docs/method.md#buffer-fill).
//
// masks/visitNNNN_FRAME.png: one augmented visit as the backbone saw it (the warped gray image,
// black where the augmentation left the source frame), FocusTune's allowed cells tinted green
// and the cells drawn into the training buffer as pure red dots at the cell centres, like the
// FocusTune paper's sampling figure. Pixels outside allowed cells stay gray (R = G = B).
//
// training.svg: the batch loss and the share of valid predictions per iteration.
#include <cstdint>
#include <string>
#include <vector>

#include "records/training_row.h"
#include "records/visit_picture.h"

namespace focustune::debug {

// DIR/masks/visit0003_frame-000012.png for visit 3 of frame "frame-000012.color.png".
std::string mask_picture_path(const std::string& debug_dir, uint64_t visit, const std::string& frame_name);

void write_mask_picture(const std::string& path, const records::VisitPicture& picture);

// Every head's iterations in training order; thinned to at most 2000 points per curve.
void write_training_curve(const std::string& path, const std::vector<records::TrainingRow>& rows);

// The same rows as text, for scripts that compare runs (tools/reference/train_head.py --log writes
// the columns after `head`): "head iteration lr loss valid", tab-separated, with a header line.
void write_training_table(const std::string& path, const std::vector<records::TrainingRow>& rows);

}  // namespace focustune::debug
