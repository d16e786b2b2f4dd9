// The CLI's one exit-code table (tools/overcast/cli_common.cpp, exit_codes.hpp): every error code
// of every module has a row, no row names a code that does not exist, the rows say what the README
// documents, and container codes are printed for container problems only.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "exit_codes.hpp"

namespace overcast::cli {
namespace {

using Key = std::pair<std::string, std::string>;

// Every error code of each module, by its name() (values are pinned and dense from 1).
std::set<Key> module_codes() {
  std::set<Key> out;
  for (unsigned v = 1; v <= static_cast<unsigned>(format::ErrorCode::kNonZeroPadding); ++v) {
    out.insert({"format", format::name(static_cast<format::ErrorCode>(v))});
  }
  for (const baker::ErrorCode c : baker::kErrorCodes) out.insert({"baker", baker::name(c)});
  for (unsigned v = 1; v <= static_cast<unsigned>(runtime::Errc::kLoadFailed); ++v) {
    out.insert({"runtime", runtime::name(static_cast<runtime::Errc>(v))});
  }
  for (unsigned v = 1; v <= static_cast<unsigned>(render::ErrorCode::kIo); ++v) {
    out.insert({"render", render::name(static_cast<render::ErrorCode>(v))});
  }
  return out;
}

TEST(ExitCodes, EveryCodeOfEveryModuleHasExactlyOneRow) {
  const std::set<Key> codes = module_codes();
  for (const Key& k : codes) EXPECT_NE(k.second, "unknown") << k.first;
  std::set<Key> rows;
  for (const ExitCodeRule& r : exit_code_table()) {
    const Key k{std::string(r.module), std::string(r.code)};
    EXPECT_TRUE(rows.insert(k).second) << "two rows for " << k.first << " " << k.second;
    EXPECT_TRUE(codes.count(k)) << "a row for a code that does not exist: " << k.first << " " << k.second;
    for (const ExitCode e : {r.reading, r.writing}) {
      EXPECT_TRUE(e == kExitFailure || e == kExitBadInput || e == kExitMismatch) << k.first << " " << k.second << ": " << e;
    }
  }
  EXPECT_EQ(rows, codes);
}

TEST(ExitCodes, TypedLookupsFollowTheTable) {
  for (const ExitCodeRule& r : exit_code_table()) {
    EXPECT_EQ(exit_code_for(r.module, r.code, Stage::kReading), r.reading);
    EXPECT_EQ(exit_code_for(r.module, r.code, Stage::kWriting), r.writing);
  }
  // The distinctions the commands rely on.
  EXPECT_EQ(exit_code(baker::ErrorCode::kInvalidArgument, Stage::kReading), kExitBadInput);  // a refused setting
  EXPECT_EQ(exit_code(baker::ErrorCode::kTracer, Stage::kReading), kExitFailure);            // Embree failed
  EXPECT_EQ(exit_code(baker::ErrorCode::kShardMismatch, Stage::kReading), kExitMismatch);
  EXPECT_EQ(exit_code(format::ErrorCode::kIo, Stage::kReading), kExitBadInput);   // an unreadable input
  EXPECT_EQ(exit_code(format::ErrorCode::kIo, Stage::kWriting), kExitFailure);    // an unwritable output
  EXPECT_EQ(exit_code(render::ErrorCode::kNoDevice, Stage::kReading), kExitFailure);
  EXPECT_EQ(exit_code(runtime::Errc::kBadContainer, Stage::kReading), kExitBadInput);
  EXPECT_EQ(exit_code_for("format", "no_such_code", Stage::kReading), kExitFailure);
}

// The README's "Exit codes" table lists the same rows: "| module | code | reading | writing |".
TEST(ExitCodes, TheReadmeDocumentsTheTable) {
  const std::string readme = std::string(OVERCAST_SOURCE_DIR) + "/README.md";
  std::ifstream in(readme);
  ASSERT_TRUE(in) << readme;
  std::set<std::tuple<std::string, std::string, int, int>> documented, table;
  std::string line;
  bool in_section = false;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) in_section = line == "## Exit codes";
    if (!in_section || line.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line.substr(1));
    for (std::string cell; std::getline(ss, cell, '|');) {
      const auto b = cell.find_first_not_of(" `"), e = cell.find_last_not_of(" `");
      cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
    }
    ASSERT_GE(cells.size(), 4u) << line;
    documented.insert({cells[0], cells[1], std::stoi(cells[2]), std::stoi(cells[3])});
  }
  for (const ExitCodeRule& r : exit_code_table()) {
    table.insert({std::string(r.module), std::string(r.code), r.reading, r.writing});
  }
  EXPECT_EQ(documented, table);
}

TEST(ExitCodes, ContainerCodesArePrintedForContainerProblemsOnly) {
  const format::Error argument{format::ErrorCode::kInvalidArgument, 0, "--max-memory: not a size"};
  EXPECT_EQ(error_text(argument), "--max-memory: not a size");
  const format::Error hash{format::ErrorCode::kSectionHash, 96, "stored bytes differ"};
  EXPECT_EQ(error_text(hash), "OVC0009 at byte 96: stored bytes differ");
  EXPECT_EQ(error_text(baker::Error{baker::ErrorCode::kInvalidArgument, "sky 'x': unknown"}), "sky 'x': unknown");
}

}  // namespace
}  // namespace overcast::cli
