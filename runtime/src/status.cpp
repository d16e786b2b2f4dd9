#include <overcast/runtime/status.hpp>

namespace overcast::runtime {

const char* errc_name(Errc code) {
  switch (code) {
    case Errc::kOk: return "ok";
    case Errc::kOverBudget: return "over_budget";
    case Errc::kInvalidArgument: return "invalid_argument";
    case Errc::kBadContainer: return "bad_container";
    case Errc::kNotResident: return "not_resident";
    case Errc::kAtlasFull: return "atlas_full";
    case Errc::kLoadFailed: return "load_failed";
  }
  return "unknown";
}

}  // namespace overcast::runtime
