// The --json documents of `overcast inspect` (a container's version and section table) and
// `overcast validate` (the full check's diagnostics), shared with the Python module (python/), so
// both give the same keys and values.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include <overcast/format/container.hpp>

namespace overcast::tools {

/// {file, version, sections[{name, type, flags, required, known, compression, record_version,
/// records, record_bytes, offset, stored_bytes, decoded_bytes, hash}], total_bytes,
/// total_stored_bytes, total_decoded_bytes}; reads the table only.
nlohmann::json inspect_json(const std::string& file, const format::Container& container);

/// {file, valid, diagnostics[{code (OVC####), number, offset, message}]}.
nlohmann::json validate_json(const std::string& file, const format::ValidationReport& report);

}  // namespace overcast::tools
