// zstd sections (spec/container.md section 4). The frame header is untrusted: its window and
// content size are checked before a byte is decoded, and decoding goes into caller memory with a
// bounded per-thread context, so a hostile frame cannot make the reader allocate. The growing
// decoder (Container::decode) allocates only as the frame produces bytes, never trusting the
// declared size, which open() has already capped (kMaxZstdDecodedTotal).
#define ZSTD_STATIC_LINKING_ONLY  // ZSTD_getFrameHeader, ZSTD_frameHeader
#include <zstd.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>

#include "layout.hpp"

namespace overcast::format::detail {
namespace {

Error err(const SectionInfo& s, std::string msg) {
  return Error{ErrorCode::kDecompress, s.offset, "section '" + section_type_name(s.type) + "': " + std::move(msg)};
}

struct DctxDeleter {
  void operator()(ZSTD_DCtx* d) const { ZSTD_freeDCtx(d); }
};

// One per thread: creating a context costs an allocation per decode otherwise, and a context is
// not safe to share between threads.
ZSTD_DCtx* thread_dctx() {
  thread_local std::unique_ptr<ZSTD_DCtx, DctxDeleter> ctx(ZSTD_createDCtx());
  return ctx.get();
}

}  // namespace

Result<void> check_zstd_frame_header(const SectionInfo& s, std::span<const std::byte> stored) {
  if (s.decoded_size / kMaxZstdRatio > s.stored_size) {
    return err(s, "decoded_size " + std::to_string(s.decoded_size) + " is impossible for a " +
                      std::to_string(s.stored_size) + "-byte zstd frame");
  }
  ZSTD_frameHeader h{};
  const std::size_t r = ZSTD_getFrameHeader(&h, stored.data(), stored.size());
  if (ZSTD_isError(r)) return err(s, std::string("not a zstd frame: ") + ZSTD_getErrorName(r));
  if (r != 0) return err(s, "zstd frame header truncated");
  if (h.frameType != ZSTD_frame) return err(s, "skippable zstd frame where a data frame is required");
  if (h.windowSize > kMaxZstdWindow) {
    return err(s, "zstd window of " + std::to_string(h.windowSize) + " bytes exceeds the 8 MiB limit");
  }
  if (h.frameContentSize != ZSTD_CONTENTSIZE_UNKNOWN && h.frameContentSize != s.decoded_size) {
    return err(s, "zstd frame declares " + std::to_string(h.frameContentSize) + " bytes but decoded_size is " +
                      std::to_string(s.decoded_size));
  }
  return {};
}

namespace {

// The checks shared by both decoders: the header (again: s may be a caller-made copy), exactly one
// frame, nothing after it. Returns the thread's context, reset and window-capped.
Result<ZSTD_DCtx*> prepare_decode(const SectionInfo& s, std::span<const std::byte> stored) {
  OVERCAST_TRY(check_zstd_frame_header(s, stored));
  const std::size_t frame = ZSTD_findFrameCompressedSize(stored.data(), stored.size());
  if (ZSTD_isError(frame)) return err(s, std::string("corrupt zstd frame: ") + ZSTD_getErrorName(frame));
  if (frame != stored.size()) {
    return err(s, "zstd frame is " + std::to_string(frame) + " bytes but the section stores " +
                      std::to_string(stored.size()));
  }
  ZSTD_DCtx* d = thread_dctx();
  if (d == nullptr) return err(s, "cannot create a zstd decoder (out of memory)");
  ZSTD_DCtx_reset(d, ZSTD_reset_session_and_parameters);
  ZSTD_DCtx_setParameter(d, ZSTD_d_windowLogMax, 23);
  return d;
}

}  // namespace

Result<std::vector<std::byte>> zstd_decode_growing(const SectionInfo& s, std::span<const std::byte> stored) {
  auto prepared = prepare_decode(s, stored);
  if (!prepared) return prepared.error();
  ZSTD_DCtx* d = prepared.value();
  if (s.decoded_size > SIZE_MAX) return err(s, "decoded_size " + std::to_string(s.decoded_size) + " does not fit in memory");
  const auto want = static_cast<std::size_t>(s.decoded_size);
  // The first allocation holds a typical section whole; after that the buffer doubles, but only
  // once the frame has filled it, so a frame that lies about its size costs what it produces.
  constexpr std::size_t kFirstChunk = std::size_t{1} << 20;
  std::vector<std::byte> out(std::min(want, kFirstChunk));
  std::byte spare[64];  // where output past decoded_size would go (it is an error)
  ZSTD_inBuffer in{stored.data(), stored.size(), 0};
  std::size_t produced = 0;
  for (;;) {
    if (produced == out.size() && out.size() < want) out.resize(out.size() <= want / 2 ? 2 * out.size() : want);
    const bool full = produced == out.size();
    ZSTD_outBuffer ob = full ? ZSTD_outBuffer{spare, sizeof spare, 0} : ZSTD_outBuffer{out.data(), out.size(), produced};
    const std::size_t in_before = in.pos;
    const std::size_t r = ZSTD_decompressStream(d, &ob, &in);
    if (ZSTD_isError(r)) {
      return err(s, std::string("zstd decode failed: ") + ZSTD_getErrorName(r) + " (decoded_size " +
                        std::to_string(s.decoded_size) + ")");
    }
    if (full && ob.pos != 0) {
      return err(s, "zstd frame decodes to more than decoded_size " + std::to_string(s.decoded_size) + " bytes");
    }
    const bool progress = in.pos != in_before || (!full && ob.pos != produced);
    if (!full) produced = ob.pos;
    if (r == 0) break;  // the frame is complete and flushed
    if (!progress) return err(s, "zstd frame is truncated after " + std::to_string(produced) + " decoded bytes");
  }
  if (produced != want) {
    return err(s, "zstd frame decoded to " + std::to_string(produced) + " bytes, decoded_size is " +
                      std::to_string(s.decoded_size));
  }
  return out;
}

Result<void> zstd_decode(const SectionInfo& s, std::span<const std::byte> stored, std::span<std::byte> dst) {
  auto prepared = prepare_decode(s, stored);
  if (!prepared) return prepared.error();
  ZSTD_DCtx* d = prepared.value();
  const std::size_t got = ZSTD_decompressDCtx(d, dst.data(), s.decoded_size, stored.data(), stored.size());
  if (ZSTD_isError(got)) return err(s, std::string("zstd decode failed: ") + ZSTD_getErrorName(got));
  if (got != s.decoded_size) {
    return err(s, "zstd frame decoded to " + std::to_string(got) + " bytes, decoded_size is " +
                      std::to_string(s.decoded_size));
  }
  return {};
}

}  // namespace overcast::format::detail
