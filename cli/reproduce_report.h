// `bipedlqr reproduce`'s outputs from a thesis::ThesisStudy: the Markdown report, the JSON document
// (README, "bipedlqr reproduce") and the figure and trajectory files.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/preset/thesis_study.h"

namespace bipedlqr::cli {

struct ReproduceReport {
  std::string markdown;
  nlohmann::json json;
  std::vector<std::pair<std::string, std::string>> files;  ///< name in the output directory → content
};

ReproduceReport render_reproduce(const thesis::ThesisStudy& study);

}  // namespace bipedlqr::cli
