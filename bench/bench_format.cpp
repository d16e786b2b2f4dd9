// Container costs against the plain alternatives, measured alternately in the same loop so that
// machine noise hits both sides alike:
//   BM_OpenValidateView: Container::open + validate (every hash) + typed view of a 64 MiB file,
//     against read() of the same file into a reused buffer (ratio_read_over_container) and into a
//     freshly allocated one (ratio_fresh_read_over_container). > 1: the container is faster.
//   BM_ZstdSectionDecode: Container::decode_into of a zstd section against ZSTD_decompressDCtx on
//     the same frame into the same buffer. ratio = t_direct / t_container (goal >= 0.95).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <unistd.h>
#include <zstd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>

namespace {

using namespace overcast::format;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kVertices = 16u << 20;  // 4-byte records: 64 MiB

BakeData big_bake() {
  BakeData d;
  d.layout.kind = static_cast<std::uint32_t>(ProbeLayoutKind::kExplicit);
  d.vertices.resize(kVertices);
  std::uint32_t x = 12345;
  for (auto& v : d.vertices) {
    x = x * 1664525u + 1013904223u;  // LCG: bits that compress a little, like quantized lighting
    v.bits = (x >> 8) & 0x00FF0FFFu;
  }
  MeshEntry m;
  m.vertex_count = static_cast<std::uint32_t>(kVertices);
  d.meshes.push_back(m);
  StreamingCell cell;
  cell.mesh_count = 1;
  cell.vertex_count = kVertices;
  d.cells.push_back(cell);
  return d;
}

void remove_big_file();

const std::string& big_file() {
  static const std::string path = [] {
    const std::string p = (std::filesystem::temp_directory_path() / ("overcast_bench_format_" + std::to_string(::getpid()) + ".ovc")).string();
    if (auto r = write_bake_file(p, big_bake()); !r) {
      std::fprintf(stderr, "bench_format: %s\n", to_string(r.error()).c_str());
      std::exit(1);
    }
    return p;
  }();
  // Registered after `path` is built, so it runs before `path` is destroyed.
  static const bool cleanup_registered = (std::atexit(remove_big_file), true);
  (void)cleanup_registered;
  return path;
}

void remove_big_file() {
  std::error_code ignored;
  std::filesystem::remove(big_file(), ignored);
}

// read() of the whole file into dst (the baseline: the page cache copied into memory).
void read_whole(const std::string& path, char* dst, std::size_t size) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  std::size_t got = 0;
  while (fd >= 0 && got < size) {
    const ssize_t n = ::read(fd, dst + got, size - got);
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  if (fd >= 0) ::close(fd);
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void BM_OpenValidateView(benchmark::State& state) {
  const std::string& path = big_file();
  const auto size = std::filesystem::file_size(path);
  std::vector<char> buffer(size);
  double t_read = 0, t_fresh = 0, t_ours = 0;
  for (auto _ : state) {
    auto t0 = Clock::now();
    read_whole(path, buffer.data(), size);
    benchmark::DoNotOptimize(buffer.data());
    t_read += seconds_since(t0);

    // What a reader without mmap really pays: read() into memory it has just allocated.
    t0 = Clock::now();
    {
      std::unique_ptr<char[]> fresh(new char[size]);
      read_whole(path, fresh.get(), size);
      benchmark::DoNotOptimize(fresh.get());
    }
    t_fresh += seconds_since(t0);

    t0 = Clock::now();
    OpenOptions prefault;
    prefault.prefault = true;  // as validate_file does: everything is read right away
    auto c = Container::open(path, prefault);
    const bool valid = c && validate_memory(c->bytes()).valid;
    auto v = typed_view<overcast::codec::VertexLuminanceRecord>(c.value(), *c->find(SectionType::kVertexLuminance));
    if (!valid || !v || v->size() != kVertices) state.SkipWithError("container check failed");
    benchmark::DoNotOptimize(v->data());
    t_ours += seconds_since(t0);
  }
  state.counters["ratio_read_over_container"] = t_read / t_ours;
  state.counters["ratio_fresh_read_over_container"] = t_fresh / t_ours;
  state.counters["container_GBps"] = static_cast<double>(size) * state.iterations() / t_ours / 1e9;
  state.counters["read_GBps"] = static_cast<double>(size) * state.iterations() / t_read / 1e9;
}
BENCHMARK(BM_OpenValidateView)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The same without prefaulting: what a plain Container::open + validate costs.
void BM_OpenLazyValidateView(benchmark::State& state) {
  const std::string& path = big_file();
  const auto size = std::filesystem::file_size(path);
  std::vector<char> buffer(size);
  double t_read = 0, t_ours = 0;
  for (auto _ : state) {
    auto t0 = Clock::now();
    const int fd = ::open(path.c_str(), O_RDONLY);
    std::size_t got = 0;
    while (got < size) {
      const ssize_t n = ::read(fd, buffer.data() + got, size - got);
      if (n <= 0) break;
      got += static_cast<std::size_t>(n);
    }
    ::close(fd);
    benchmark::DoNotOptimize(buffer.data());
    t_read += seconds_since(t0);
    t0 = Clock::now();
    auto c = Container::open(path);
    if (!c || !validate_memory(c->bytes()).valid) state.SkipWithError("container check failed");
    t_ours += seconds_since(t0);
  }
  state.counters["ratio_read_over_container"] = t_read / t_ours;
}
BENCHMARK(BM_OpenLazyValidateView)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_ZstdSectionDecode(benchmark::State& state) {
  const std::size_t records = static_cast<std::size_t>(state.range(0));
  BakeData d = big_bake();
  d.vertices.resize(records);
  d.meshes[0].vertex_count = static_cast<std::uint32_t>(records);
  d.cells[0].vertex_count = records;
  BakeWriteOptions o;
  o.compress_records = true;
  o.container.zstd_level = 3;
  auto bytes = write_container(bake_sections(d, o).value(), o.container);
  auto c = Container::from_memory(bytes.value());
  const SectionInfo& s = *c->find(SectionType::kVertexLuminance);
  const auto frame = c->stored_bytes(s);
  std::vector<std::byte> dst(s.decoded_size);
  ZSTD_DCtx* dctx = ZSTD_createDCtx();
  double t_direct = 0, t_ours = 0;
  for (auto _ : state) {
    auto t0 = Clock::now();
    const std::size_t n = ZSTD_decompressDCtx(dctx, dst.data(), dst.size(), frame.data(), frame.size());
    if (n != s.decoded_size) state.SkipWithError("zstd failed");
    benchmark::DoNotOptimize(dst.data());
    t_direct += seconds_since(t0);

    t0 = Clock::now();
    if (!c->decode_into(s, dst)) state.SkipWithError("decode_into failed");
    benchmark::DoNotOptimize(dst.data());
    t_ours += seconds_since(t0);
  }
  ZSTD_freeDCtx(dctx);
  state.counters["ratio_direct_over_container"] = t_direct / t_ours;
  state.counters["compression_ratio"] = static_cast<double>(s.decoded_size) / static_cast<double>(s.stored_size);
  state.counters["container_GBps"] = static_cast<double>(s.decoded_size) * state.iterations() / t_ours / 1e9;
}
BENCHMARK(BM_ZstdSectionDecode)->Arg(1 << 14)->Arg(1 << 20)->Arg(4 << 20)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
