#include "core/signals/signals.h"

namespace heatmpc {

const char* SetpointSourceName(SetpointSource source) {
  switch (source) {
    case SetpointSource::kInitial:
      return "initial";
    case SetpointSource::kComfortMpc:
      return "comfort_mpc";
    case SetpointSource::kFlexOff:
      return "flex_off";
    case SetpointSource::kFallback:
      return "fallback";
    case SetpointSource::kRuleBased:
      return "rule_based";
  }
  return "unknown";
}

}  // namespace heatmpc
