// Replays inputs through a fuzz target without libFuzzer (the ordinary GCC build): every file
// named on the command line, and every file under every folder named (recursively, in name
// order), is read into a buffer of exactly its size and passed to LLVMFuzzerTestOneInput once.
// A crash or a broken invariant aborts, which fails the CTest test. Exit 1 when a path does not
// exist or nothing was run.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "fuzz_common.hpp"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg(argv[i]);
    std::error_code ec;
    if (fs::is_directory(arg, ec)) {
      std::vector<fs::path> found;
      for (const auto& e : fs::recursive_directory_iterator(arg, ec)) {
        if (e.is_regular_file()) found.push_back(e.path());
      }
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(arg, ec)) {
      files.push_back(arg);
    } else {
      std::fprintf(stderr, "standalone fuzz driver: %s: no such file or folder\n", argv[i]);
      return 1;
    }
  }
  std::size_t run = 0;
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.eof() && in.fail()) {
      std::fprintf(stderr, "standalone fuzz driver: %s: cannot read\n", f.c_str());
      return 1;
    }
    // A heap block of exactly the input's size, as libFuzzer passes it: reads past the end are
    // caught by AddressSanitizer in the sanitizer build.
    std::unique_ptr<std::uint8_t[]> data(new std::uint8_t[std::max<std::size_t>(bytes.size(), 1)]);
    std::copy(bytes.begin(), bytes.end(), data.get());
    std::fprintf(stderr, "running %s (%zu bytes)\n", f.c_str(), bytes.size());
    LLVMFuzzerTestOneInput(data.get(), bytes.size());
    ++run;
  }
  std::fprintf(stderr, "%zu inputs ran without a crash or a broken invariant\n", run);
  if (run == 0) {
    std::fprintf(stderr, "standalone fuzz driver: no inputs (usage: %s FILE_OR_FOLDER...)\n", argv[0]);
    return 1;
  }
  return 0;
}
