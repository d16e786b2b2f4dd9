#include <overcast/format/csv.hpp>

#include <cctype>
#include <charconv>
#include <algorithm>
#include <cmath>
#include <limits>
#include <system_error>
#include <utility>

namespace overcast::format {
namespace {

bool is_blank(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && is_blank(s[a])) ++a;
  while (b > a && is_blank(s[b - 1])) --b;
  return s.substr(a, b - a);
}

}  // namespace

std::optional<std::size_t> CsvHeader::find(std::string_view name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return i;
  }
  return std::nullopt;
}

CsvReader::CsvReader(std::string_view text, std::string name) : text_(text), name_(std::move(name)) {}

bool CsvReader::read_record(CsvRecord& out) {
  while (pos_ < text_.size()) {
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    std::string_view line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++line_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::string_view t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    out.line = line_;
    out.text = line;
    out.cells.clear();
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      if (comma == std::string_view::npos) {
        out.cells.push_back(trim(line.substr(start)));
        break;
      }
      out.cells.push_back(trim(line.substr(start, comma - start)));
      start = comma + 1;
    }
    return true;
  }
  return false;
}

Result<std::optional<CsvHeader>> CsvReader::read_header(CsvHeaderRule rule) {
  CsvRecord first;
  if (!read_record(first)) {
    if (rule == CsvHeaderRule::kRequired) return error("empty file (expected a header line)");
    return std::optional<CsvHeader>{};
  }
  if (rule == CsvHeaderRule::kOptional && parse_csv_number(first.cells.front())) {
    pending_ = std::move(first);
    return std::optional<CsvHeader>{};
  }
  CsvHeader h;
  h.line = first.line;
  for (const std::string_view c : first.cells) {
    std::string n(c);
    for (char& ch : n) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (h.find(n)) return error_at(first, "the header names the column '" + csv_excerpt(n) + "' twice");
    h.names.push_back(std::move(n));
  }
  return std::optional<CsvHeader>(std::move(h));
}

bool CsvReader::next(CsvRecord& out) {
  if (pending_) {
    out = std::move(*pending_);
    pending_.reset();
    return true;
  }
  return read_record(out);
}

Error CsvReader::error_at(const CsvRecord& record, std::string_view what) const {
  return Error{ErrorCode::kInvalidArgument, 0, name_ + ":" + std::to_string(record.line) + ": " + std::string(what)};
}

Error CsvReader::error(std::string_view what) const {
  return Error{ErrorCode::kInvalidArgument, 0, name_ + ": " + std::string(what)};
}

std::optional<double> parse_csv_number(std::string_view cell) {
  if (!cell.empty() && cell.front() == '+') {
    cell.remove_prefix(1);
    if (!cell.empty() && (cell.front() == '-' || cell.front() == '+')) return std::nullopt;
  }
  if (cell.empty()) return std::nullopt;
  double v = 0.0;
  const char* end = cell.data() + cell.size();
  const auto [ptr, ec] = std::from_chars(cell.data(), end, v, std::chars_format::general);
  if (ec != std::errc() || ptr != end || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<float> parse_csv_float(std::string_view cell) {
  const auto v = parse_csv_number(cell);
  if (!v || std::fabs(*v) > static_cast<double>(std::numeric_limits<float>::max())) return std::nullopt;
  return static_cast<float>(*v);
}

Result<void> csv_floats(const CsvReader& reader, const CsvRecord& record, std::span<float> out,
                        std::string_view what) {
  const auto expected = [&] {
    return reader.error_at(record, "expected " + std::string(what) + " (" + std::to_string(out.size()) +
                                       " finite numbers), got '" + csv_excerpt(record.text) + "'");
  };
  if (record.cells.size() != out.size()) return expected();
  // The field names, when `what` lists one per value ("x,y,z").
  std::vector<std::string_view> names;
  for (std::size_t start = 0; start <= what.size();) {
    const std::size_t comma = std::min(what.find(',', start), what.size());
    names.push_back(what.substr(start, comma - start));
    start = comma + 1;
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto d = parse_csv_number(record.cells[i]);
    if (!d) return expected();
    // Finite as a double but not as a float (1e39) would become an infinite float.
    if (std::fabs(*d) > static_cast<double>(std::numeric_limits<float>::max())) {
      const std::string field = names.size() == out.size() ? std::string(names[i]) : "value " + std::to_string(i + 1);
      return reader.error_at(record, field + " is out of range (beyond 3.4e38): '" + csv_excerpt(record.text) + "'");
    }
    out[i] = static_cast<float>(*d);
  }
  return {};
}

std::string csv_excerpt(std::string_view text) {
  if (text.size() <= 80) return std::string(text);
  return std::string(text.substr(0, 80)) + "...";
}

}  // namespace overcast::format
