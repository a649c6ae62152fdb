// teleop_record --export: a recording's messages decoded into per-topic tables, written as one
// CSV per topic or as one MATLAB .mat file (libmatio) holding one struct of columns per topic.
#pragma once

#include <string>

namespace teleop::record_tool {

enum class ExportFormat { csv, mat };

// True when this build can write .mat files (libmatio was found).
[[nodiscard]] bool mat_export_available() noexcept;

// Exports `mcap_path` into `out_dir` (created if needed). Returns the summary JSON line;
// `exit_code` is 0, 1 when the file cannot be read or an output cannot be written, 2 when the
// format is not available in this build.
[[nodiscard]] std::string export_recording(const std::string& mcap_path, const std::string& out_dir,
                                           ExportFormat format, int& exit_code);

// "rt/teleop/leader/state" -> "rt_teleop_leader_state": a MATLAB identifier and a file name.
[[nodiscard]] std::string table_name(const std::string& topic);

}  // namespace teleop::record_tool
