// Small JSON pieces for the CLI's one-line-per-frame stats (--stats-jsonl).
#pragma once

#include <filesystem>
#include <string>

namespace tessera::cli {

// A JSON string literal, quotes included.
std::string jsonString(const std::string& s);
inline std::string jsonString(const std::filesystem::path& p) { return jsonString(p.string()); }

// A finite number as JSON, round-trippable (%.17g); null for NaN or infinity.
std::string jsonNumber(double v);

// `json` with the whitespace between tokens removed: one line.
std::string compactJson(const std::string& json);

}  // namespace tessera::cli
