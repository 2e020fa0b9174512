// libFuzzer harness over the gait-file reader: the bytes are a gait file, read (parse_gait_file),
// matched to the thesis' coordinates for both phases (gait_for_phase: the mirror, the reorder) and
// turned into a gait evaluated mid-SSP, as `--gait` does before a run. An InvalidArgument is the
// documented answer to a bad file; any other exception, a crash, a sanitizer report or a hang is a
// finding.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "runtime/common/error.h"
#include "runtime/gait/gait_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {  // NOLINT(readability-identifier-naming)
  static const std::vector<std::string> kRight = {"right_knee", "right_hip", "left_hip", "right_ankle", "left_knee"};
  static const std::vector<std::string> kLeft = {"left_knee", "left_hip", "right_hip", "left_ankle", "right_knee"};
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const bipedlqr::gait::GaitFile file = bipedlqr::gait::parse_gait_file(text, "fuzz.toml");
    for (const auto& [phase, coordinates] : {std::pair{"right_ssp", &kRight}, std::pair{"left_ssp", &kLeft}}) {
      try {
        const bipedlqr::gait::Gait gait(bipedlqr::gait::gait_for_phase(file, phase, *coordinates), 0.9);
        (void)gait.position(0.45);
      } catch (const bipedlqr::InvalidArgument&) {}
    }
  } catch (const bipedlqr::InvalidArgument&) {}
  return 0;
}
