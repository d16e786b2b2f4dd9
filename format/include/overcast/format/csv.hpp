// The one reader of the CSV files overcast accepts from outside (spec/interchange.md, "CSV
// rules"): interchange probes and rays (convert), probe positions (bake --probes), camera paths
// (audit --camera-path) and sample points (sample --points). Untrusted input: every problem is an
// Error (kInvalidArgument) whose message names the file, the line and what was there
// ("pts.csv:3: ..."). Nothing throws.
//
// Rules, in short: records are lines ('\n' or "\r\n"); blank lines and lines whose first
// non-blank character is '#' are skipped (they still count for line numbers); cells are split at
// every ',' (no quoting) and trimmed of spaces and tabs; numbers are std::from_chars decimal
// numbers (C locale, an optional leading '+'), finite only.
//
// Thread-compatible: a CsvReader is used from one thread; the free functions are pure.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <overcast/format/result.hpp>

namespace overcast::format {

/// One record (a non-blank, non-comment line). The views point into the text given to the
/// CsvReader, which must outlive them.
struct CsvRecord {
  std::size_t line = 0;                 ///< 1-based line number in the file
  std::string_view text;                ///< the whole line, without the line break
  std::vector<std::string_view> cells;  ///< trimmed cells; "a,,b" has an empty middle cell
};

/// The header record: column names, trimmed and lower-cased.
struct CsvHeader {
  std::size_t line = 0;
  std::vector<std::string> names;
  /// Index of the column called `name` (lower case), if there is one.
  std::optional<std::size_t> find(std::string_view name) const;
};

enum class CsvHeaderRule {
  kRequired,  ///< the first record is the header
  kOptional,  ///< the first record is a header when its first cell is not a number
};

class CsvReader {
 public:
  /// `name` (the file name) starts every error message.
  /// The reader and its records keep views into `text`, which must outlive them.
  CsvReader(std::string_view text, std::string name);
  CsvReader(const char* text, std::string name) : CsvReader(std::string_view(text), std::move(name)) {}
  CsvReader(std::string&& text, std::string name) = delete;  // a temporary would dangle

  /// Reads the header by `rule`. Call at most once, before next(). Errors: an empty file (no
  /// record at all) under kRequired; a header that names a column twice.
  Result<std::optional<CsvHeader>> read_header(CsvHeaderRule rule);

  /// The next record, skipping blank and comment lines; false at the end of the text.
  bool next(CsvRecord& out);

  const std::string& name() const { return name_; }
  /// "name:line: what".
  Error error_at(const CsvRecord& record, std::string_view what) const;
  /// "name: what".
  Error error(std::string_view what) const;

 private:
  bool read_record(CsvRecord& out);

  std::string_view text_;
  std::string name_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
  std::optional<CsvRecord> pending_;  // a first data record read_header() looked at
};

/// A cell as a finite double: std::from_chars (general format, C locale) over the whole cell,
/// one leading '+' allowed; empty cells, trailing text, hex, inf, nan and values outside the
/// double range are refused (nullopt).
std::optional<double> parse_csv_number(std::string_view cell);

/// The same, within the float range (|v| <= 3.4e38; smaller magnitudes round to a float).
std::optional<float> parse_csv_float(std::string_view cell);

/// The record as exactly out.size() finite floats, else an error naming the line, `what` (e.g.
/// "x,y,z") and the line's text (shortened to 80 characters).
Result<void> csv_floats(const CsvReader& reader, const CsvRecord& record, std::span<float> out,
                        std::string_view what);

/// A line's text for an error message: at most 80 characters, then "...".
std::string csv_excerpt(std::string_view text);

}  // namespace overcast::format
