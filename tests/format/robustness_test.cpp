// Hostile input: every byte flip, corrupt zstd frames with re-sealed hashes, and frames that
// declare huge windows or sizes. Never a crash, never a large allocation.
#include <gtest/gtest.h>

#include <zstd.h>

#include <algorithm>
#include <cstring>

#include "zstd_frames.hpp"
#include "format_test_util.hpp"
#include <overcast/format/container.hpp>
#include <overcast/format/lighting.hpp>

#include "alloc_tracker.hpp"

namespace overcast::format {
namespace {

using testing::Bytes;
using testing::get;
using testing::put;

Bytes sample_file(bool compress) {
  BakeWriteOptions o;
  o.compress_records = compress;
  o.compress_authoring = compress;
  auto s = bake_sections(testing::sample_bake(), o);
  return testing::must(write_container(s.value(), o.container));
}

// Rejected by validate, or (if accepted) read back as exactly the original bake; in every case
// every entry point returns instead of crashing.
// Returns whether validate accepted the file.
bool check_rejected_or_identical(const Bytes& b, const BakeData* original, const std::string& what) {
  const auto report = validate_memory(b);
  auto c = Container::from_memory(b);
  if (!c) {
    EXPECT_FALSE(report.valid) << what;
    return report.valid;
  }
  auto back = read_bake(c.value());
  if (report.valid) {
    EXPECT_TRUE(back) << what;
    if (back && original != nullptr) {
      EXPECT_TRUE(testing::same_bake(*original, back.value())) << what;
    }
  }
  for (const auto& s : c->sections()) {
    std::vector<std::byte> dst(std::min<std::uint64_t>(s.decoded_size, 1u << 20));
    (void)c->decode_into(s, dst);
  }
  return report.valid;
}

TEST(FormatRobustness, EverySingleByteFlipRejectedOrIdentical) {
  const BakeData original = testing::sample_bake();
  for (bool compress : {false, true}) {
    Bytes b = sample_file(compress);
    const std::size_t table = testing::table_end(b);
    for (std::size_t i = 0; i < b.size(); ++i) {
      // Every byte inverted; in the header and table (where single bits are fields) also bit 0.
      for (unsigned char mask : {0xFF, 0x01}) {
        if (mask == 0x01 && i >= table) continue;
        b[i] ^= std::byte{mask};
        const std::string what = "flip " + std::to_string(mask) + " at " + std::to_string(i);
        EXPECT_FALSE(check_rejected_or_identical(b, &original, what)) << what << ": byte covered by no check";
        b[i] ^= std::byte{mask};
        if (::testing::Test::HasFailure()) return;
      }
    }
  }
}

// The hash normally stops corrupt frames before the decoder sees them; re-sealing it after each
// flip puts the zstd decoder and the content checks in front of the damage. A frame that still
// decodes is a different, possibly valid file: it must then read back, but not as the original.
TEST(FormatRobustness, CorruptZstdFramesWithValidHashesNeverCrash) {
  const Bytes good = sample_file(true);
  for (std::uint32_t t : {2u, 3u, 5u, 7u, 257u}) {
    const std::uint32_t k = testing::entry_of_type(good, t);
    const std::size_t e = testing::entry_at(good, k);
    const auto off = get<std::uint64_t>(good, e + 32), size = get<std::uint64_t>(good, e + 40);
    for (std::uint64_t i = 0; i < size; ++i) {
      Bytes b = good;
      b[off + i] ^= std::byte{0x5A};
      testing::reseal_section(b, k);
      check_rejected_or_identical(b, nullptr, "type " + std::to_string(t) + " frame byte " + std::to_string(i));
      if (::testing::Test::HasFailure()) return;
    }
  }
}

// A file with one optional zstd section holding `frame`, sized as the frame claims.
Bytes file_with_frame(const std::vector<std::byte>& frame, std::uint64_t decoded_size) {
  SectionInput s;
  s.type = 2000;
  s.flags = 0;
  s.compression = Compression::kZstd;
  s.data = frame;
  s.pre_encoded = true;
  s.decoded_size = decoded_size;
  return testing::must(write_container(std::span(&s, 1)));
}

// Frames built by hand from RFC 8878 so their headers say exactly what the test needs.
std::vector<std::byte> raw_block_frame(std::uint8_t descriptor, std::vector<std::uint8_t> header_fields,
                                       std::size_t payload) {
  std::vector<std::uint8_t> f = {0x28, 0xB5, 0x2F, 0xFD, descriptor};
  f.insert(f.end(), header_fields.begin(), header_fields.end());
  const std::uint32_t block = static_cast<std::uint32_t>(payload << 3) | 1u;  // raw, last
  f.push_back(block & 0xFF);
  f.push_back((block >> 8) & 0xFF);
  f.push_back((block >> 16) & 0xFF);
  for (std::size_t i = 0; i < payload; ++i) f.push_back(7);
  std::vector<std::byte> out(f.size());
  std::memcpy(out.data(), f.data(), f.size());
  return out;
}

// No content size, window descriptor exponent e: window 2^(10 + e).
std::vector<std::byte> windowed_frame(int window_log, std::size_t payload) {
  return raw_block_frame(0x00, {static_cast<std::uint8_t>((window_log - 10) << 3)}, payload);
}

// Single segment with an 8-byte content size field (the window is the content size).
std::vector<std::byte> sized_frame(std::uint64_t content_size, std::size_t payload) {
  std::vector<std::uint8_t> fcs(8);
  for (int i = 0; i < 8; ++i) fcs[i] = static_cast<std::uint8_t>(content_size >> (8 * i));
  return raw_block_frame(0xE0, fcs, payload);  // FCS flag 3, single segment
}

TEST(FormatRobustness, HandMadeFramesDecode) {
  // The hand-made frames are real zstd: zstd itself decodes them.
  const auto f = sized_frame(1000, 1000);
  std::vector<std::byte> out(1000);
  EXPECT_EQ(ZSTD_decompress(out.data(), out.size(), f.data(), f.size()), 1000u);
  const Bytes file = file_with_frame(windowed_frame(20, 1000), 1000);  // outlives the Container
  auto c = Container::from_memory(file);
  ASSERT_TRUE(c);
  ASSERT_TRUE(c->decode_into(c->sections()[0], out));
  EXPECT_EQ(out[999], std::byte{7});
}

TEST(FormatRobustness, HostileZstdRejectedWithoutLargeAllocation) {
  const Bytes files[] = {
      file_with_frame(windowed_frame(27, 1000), 1000),  // 128 MiB window
      file_with_frame(windowed_frame(24, 1000), 1000),  // 16 MiB: just over the cap
      file_with_frame(sized_frame(1ull << 40, 1000), 1ull << 40),  // declares 1 TiB
      file_with_frame(sized_frame(1000, 1000), 999),  // declared size != decoded_size
      file_with_frame(windowed_frame(20, 1000), 1'000'000'000'000ull),  // table lies about size
  };
  testing_alloc::start();
  std::vector<ErrorCode> codes;
  for (const Bytes& f : files) {
    auto c = Container::from_memory(f);
    codes.push_back(c ? ErrorCode::kOk : c.error().code);
    const auto r = validate_memory(f);
    codes.push_back(r.valid ? ErrorCode::kOk : r.diagnostics[0].code);
  }
  const std::size_t largest = testing_alloc::stop();
  for (ErrorCode code : codes) EXPECT_EQ(code, ErrorCode::kDecompress);
  EXPECT_LT(largest, std::size_t{1} << 20) << "a hostile frame made the reader allocate";
  // 8 MiB exactly is allowed.
  EXPECT_TRUE(Container::from_memory(file_with_frame(windowed_frame(23, 1000), 1000)));
}

std::vector<std::byte> lying_frame(std::uint64_t content_size, std::size_t payload) {
  return overcast::test::lying_zstd_frame(content_size, payload);
}

TEST(FormatRobustness, ZstdDecodedTotalOverTheCapIsRefusedAtOpen) {
  constexpr std::uint64_t kGiB = std::uint64_t{1} << 30;
  static_assert(kMaxZstdDecodedTotal == kGiB, "spec/container.md section 4 says 1 GiB");
  // Table and frame header agree on 4 GiB; 128 KiB of raw blocks pass the 32768:1 ratio rule.
  const Bytes big = file_with_frame(lying_frame(4 * kGiB, 128 * 1024 + 16), 4 * kGiB);
  auto c = Container::from_memory(big);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, ErrorCode::kDecompress);
  EXPECT_NE(c.error().message.find("1 GiB"), std::string::npos) << c.error().message;
  EXPECT_EQ(c.error().offset, testing::entry_at(big, 0) + 48u);  // the decoded_size field
  // The cap is on the sum: two sections of 600 MiB each are refused at the second.
  SectionInput s[2];
  for (SectionInput& x : s) {
    x.type = 2000;
    x.flags = 0;
    x.compression = Compression::kZstd;
    x.pre_encoded = true;
    x.decoded_size = 600u << 20;
    x.data = lying_frame(x.decoded_size, 20000);
  }
  const Bytes two = testing::must(write_container(std::span(s, 1)));
  EXPECT_TRUE(Container::from_memory(two));
  const Bytes both = testing::must(write_container(std::span(s, 2)));
  auto b = Container::from_memory(both);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().code, ErrorCode::kDecompress);
  EXPECT_EQ(b.error().offset, testing::entry_at(both, 1) + 48u);
  EXPECT_EQ(validate_memory(both).diagnostics.at(0).code, ErrorCode::kDecompress);
}

TEST(FormatRobustness, LyingFrameUnderTheCapCostsWhatItProduces) {
  // 512 MiB declared by the table and the frame, 150 KiB actually there: every reader that
  // allocates the payload (decode, validate, read_bake) fails without committing the claim.
  const std::uint64_t claimed = std::uint64_t{512} << 20;
  const Bytes file = file_with_frame(lying_frame(claimed, std::size_t{150} * 1024), claimed);
  auto c = Container::from_memory(file);
  ASSERT_TRUE(c);
  testing_alloc::start();
  auto d = c->decode(c->sections()[0]);
  const auto report = validate_memory(file);
  const std::size_t largest = testing_alloc::stop();
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().code, ErrorCode::kDecompress);
  EXPECT_NE(d.error().message.find(std::to_string(claimed)), std::string::npos) << d.error().message;
  ASSERT_FALSE(report.valid);
  EXPECT_EQ(report.diagnostics[0].code, ErrorCode::kDecompress);
  EXPECT_LE(largest, std::size_t{1} << 20) << "the buffer grew past what the frame produced";
  // The same frame as a known section read by read_bake.
  BakeWriteOptions o;
  auto sections = bake_sections(testing::sample_bake(), o);
  ASSERT_TRUE(sections);
  overcast::test::replace_with_lying_frame(*sections, SectionType::kAuthoringProbeSh, claimed,
                                           std::size_t{150} * 1024);
  const Bytes bake_file = testing::must(write_container(*sections));
  auto bc = Container::from_memory(bake_file);
  ASSERT_TRUE(bc);
  testing_alloc::start();
  auto back = read_bake(*bc);
  EXPECT_LE(testing_alloc::stop(), std::size_t{1} << 20);
  ASSERT_FALSE(back);
  EXPECT_EQ(back.error().code, ErrorCode::kDecompress);
}

TEST(FormatRobustness, GrowingDecodeMatchesOneShotAndChecksTheLength) {
  // 5 MiB of real, compressible data: several doublings of the 1 MiB first buffer.
  std::vector<std::byte> data(5u << 20);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = std::byte(static_cast<std::uint8_t>((i * 2654435761u) >> 13));
  SectionInput in;
  in.type = 2000;
  in.flags = 0;
  in.compression = Compression::kZstd;
  in.data = data;
  WriteOptions w;
  w.zstd_level = 1;
  const Bytes file = testing::must(write_container(std::span(&in, 1), w));
  auto c = Container::from_memory(file);
  ASSERT_TRUE(c);
  auto d = c->decode(c->sections()[0]);
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_TRUE(*d == data);
  // Unknown content size: the table's decoded_size must still be exact, above or below.
  for (std::uint64_t declared : {4000u, 6000u}) {
    const Bytes f = file_with_frame(windowed_frame(20, 5000), declared);
    auto fc = Container::from_memory(f);
    ASSERT_TRUE(fc);
    auto r = fc->decode(fc->sections()[0]);
    ASSERT_FALSE(r) << declared;
    EXPECT_EQ(r.error().code, ErrorCode::kDecompress);
  }
  const Bytes exact = file_with_frame(windowed_frame(20, 5000), 5000);
  auto ec = Container::from_memory(exact);
  ASSERT_TRUE(ec);
  auto ok = ec->decode(ec->sections()[0]);
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->size(), 5000u);
  // Uncompressed sections are copied.
  const Bytes plain = sample_file(false);
  auto pc = Container::from_memory(plain);
  ASSERT_TRUE(pc);
  const SectionInfo& s0 = pc->sections()[1];
  auto copy = pc->decode(s0);
  ASSERT_TRUE(copy);
  EXPECT_TRUE(std::equal(copy->begin(), copy->end(), pc->stored_bytes(s0).begin(), pc->stored_bytes(s0).end()));
}

TEST(FormatRobustness, WriterRefusesToCompressPastTheCap) {
  SectionInput s[2];
  s[0].type = 2000;
  s[0].flags = 0;
  s[0].compression = Compression::kZstd;
  s[0].pre_encoded = true;
  s[0].decoded_size = kMaxZstdDecodedTotal - 10;
  s[0].data = lying_frame(s[0].decoded_size, 40000);
  s[1].type = 2001;
  s[1].flags = 0;
  s[1].compression = Compression::kZstd;
  s[1].data.assign(11, std::byte{1});
  auto r = write_container(std::span(s, 2));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("uncompressed"), std::string::npos) << r.error().message;
  s[1].data.resize(10);
  EXPECT_TRUE(write_container(std::span(s, 2)));
  s[1].compression = Compression::kNone;  // uncompressed data does not count
  s[1].data.resize(100);
  EXPECT_TRUE(write_container(std::span(s, 2)));
}

TEST(FormatRobustness, FrameContentSizeMustMatchDecodedSize) {
  const auto frame = sized_frame(5000, 5000);
  const Bytes ok_file = file_with_frame(frame, 5000);
  auto ok = Container::from_memory(ok_file);
  ASSERT_TRUE(ok);
  std::vector<std::byte> dst(5000);
  EXPECT_TRUE(ok->decode_into(ok->sections()[0], dst));
  for (std::byte v : dst) ASSERT_EQ(v, std::byte{7});
  // Unknown content size: accepted, but the decoded length must still be exact.
  const auto unsized = windowed_frame(20, 5000);
  const Bytes lying = file_with_frame(unsized, 6000);
  auto c = Container::from_memory(lying);
  ASSERT_TRUE(c);
  std::vector<std::byte> big(6000);
  EXPECT_EQ(c->decode_into(c->sections()[0], big).error().code, ErrorCode::kDecompress);
  // Trailing bytes after the frame.
  auto trailing = frame;
  trailing.push_back(std::byte{0});
  const Bytes trailing_file = file_with_frame(trailing, 5000);
  auto t = Container::from_memory(trailing_file);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->decode_into(t->sections()[0], dst).error().code, ErrorCode::kDecompress);
}

}  // namespace
}  // namespace overcast::format
