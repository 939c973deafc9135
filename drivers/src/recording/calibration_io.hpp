#pragma once
// Checks shared by the calibration reader and writer (and the recording writer, which refuses
// to write what the reader would reject).
#include <optional>
#include <string>

#include "dartcatch/drivers/camera_model.hpp"

namespace dartcatch::recording_detail {

// Empty when the calibration is usable; otherwise what is wrong with it.
std::optional<std::string> calibration_problem(const CameraCalibration& cal);

}  // namespace dartcatch::recording_detail
