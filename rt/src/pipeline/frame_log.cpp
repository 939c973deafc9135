#include "dartcatch/rt/pipeline/frame_log.hpp"

namespace dartcatch::rt {

const char* to_string(FrameUse use) {
  switch (use) {
    case FrameUse::used: return "used";
    case FrameUse::incomplete: return "incomplete";
    case FrameUse::missing: return "missing";
    case FrameUse::late: return "late";
  }
  return "?";
}

}  // namespace dartcatch::rt
