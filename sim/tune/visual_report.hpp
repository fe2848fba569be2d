// The visual-servo part of a tuning job's outputs: the servo's options in the tuned scenario
// file and in servo.yaml, the report's section (training runs, the validation's success rate,
// RMS error and times to 1 cm and 1 mm, failures by cause, start against tuned) and its plots
// (the RMS error's distribution over the validation seeds; the 3D error over time of the best,
// median and worst validation run with the start and with the tuned gains).
#pragma once

#include "sim/tune/tuner.hpp"

#include <string>

namespace ars::tune {

/// Whether the job tunes a visual-servo scenario.
bool has_servo(const Job& job);

/// `text` (a scenario file, already with the tuned controller.gains) with every option of
/// servo_parameters() under visual_servo replaced by g's; comments and the rest kept. Throws
/// std::runtime_error naming the key when the file does not set an option whose value changed,
/// or when the result does not read back with exactly these options.
std::string tuned_servo_text(const std::string& text, const std::string& file, const GainSet& g);

/// The servo's options as YAML (the keys of a scenario's visual_servo).
std::string servo_yaml(const GainSet& g);

/// One progress line of a validation condition's visual-servo runs ("" without a servo).
std::string visual_validation_line(const ValidationRow& row);

/// report.md's visual-servo section ("" when the job has no servo scenario).
std::string visual_section(const JobResult& r);

/// Writes rms.png and response.png into `dir` (re-simulating the best, median and worst nominal
/// validation run at both gain sets); returns a line saying what it wrote ("" without a servo or
/// a validation).
std::string write_visual_plots(const JobResult& r, const std::string& dir);

}  // namespace ars::tune
