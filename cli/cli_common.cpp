#include "cli/cli_common.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "cli/mpi_study.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/gait/gait_file.h"
#include "runtime/model/model_cache.h"
#include "runtime/model/model_library.h"
#include "runtime/preset/thesis.h"
#include "runtime/report/atomic_file.h"
#include "runtime/report/json_values.h"
#include "runtime/report/output_set.h"

namespace bipedlqr::cli {

namespace fs = std::filesystem;

json to_json(const Eigen::MatrixXd& M) { return report::json_matrix(M); }

json to_json(const Eigen::VectorXd& v) { return report::json_vector(v); }

json to_json(const Eigen::VectorXcd& v) {
  json j = json::array();
  for (long i = 0; i < v.size(); ++i) j.push_back({report::json_number(v[i].real()), report::json_number(v[i].imag())});
  return j;
}

std::string read_input(const std::string& path, const std::string& option) {
  std::stringstream ss;
  if (path == "-") {
    ss << std::cin.rdbuf();
    if (std::cin.bad()) throw InvalidArgument(option + ": cannot read standard input");
    return ss.str();
  }
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InvalidArgument(option + ": '" + path + "' is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidArgument(option + ": cannot read '" + path + "'");
  ss << in.rdbuf();
  return ss.str();
}

namespace {
bool writable_directory(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec) || ::access(dir.c_str(), W_OK | X_OK) != 0) return false;
  // access() grants root everything, and some directories take no files whatever the mode (/proc,
  // a read-only mount): create a file there, and remove it.
  static int probes = 0;
  const std::string probe =
      (dir / (".bipedlqr-probe-" + std::to_string(::getpid()) + "-" + std::to_string(++probes))).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) return errno == EEXIST;
  ::close(fd);
  ::unlink(probe.c_str());
  return true;
}
}  // namespace

void check_output_file(const std::string& path, const std::string& option) {
  if (path.empty()) throw InvalidArgument(option + ": the path is empty");
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InvalidArgument(option + ": '" + path + "' is a directory, not a file");
  fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) parent = ".";
  if (!fs::exists(parent, ec))
    throw InvalidArgument(option + ": cannot write '" + path + "': the directory '" + parent.string() +
                          "' does not exist");
  if (!writable_directory(parent))
    throw InvalidArgument(option + ": cannot write '" + path + "': '" + parent.string() +
                          "' is not a writable directory");
}

void check_output_directory(const std::string& directory, const std::string& option) {
  if (directory.empty()) throw InvalidArgument(option + ": the directory is empty");
  std::error_code ec;
  fs::path p = fs::absolute(directory, ec).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // "out/": the directory out
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec)) throw InvalidArgument(option + ": '" + directory + "' exists and is not a directory");
    const std::string why = report::output_set_refusal(directory);
    if (!why.empty()) throw InvalidArgument(option + ": " + why);
    // The set replaces it by a rename in its parent.
    if (!writable_directory(p.parent_path()))
      throw InvalidArgument(option + ": cannot replace '" + directory + "': '" + p.parent_path().string() +
                            "' is not a writable directory");
    return;
  }
  // It will be created: its nearest existing ancestor must be a directory we can write into.
  fs::path ancestor = p.parent_path();
  while (!ancestor.empty() && !fs::exists(ancestor, ec) && ancestor != ancestor.parent_path())
    ancestor = ancestor.parent_path();
  if (!writable_directory(ancestor))
    throw InvalidArgument(option + ": cannot create '" + directory + "': '" + ancestor.string() +
                          "' is not a writable directory");
}

void write_file(const std::string& path, const std::string& content) { report::write_file_atomic(path, content); }

void print_matrix(const std::string& title, const Eigen::MatrixXd& M, const std::vector<std::string>& rows,
                  const std::vector<std::string>& cols, int precision) {
  std::printf("%s\n%-14s", title.c_str(), "");
  for (long k = 0; k < M.cols(); ++k) std::printf(" %12s", k < static_cast<long>(cols.size()) ? cols[k].c_str() : "");
  std::printf("\n");
  for (long i = 0; i < M.rows(); ++i) {
    std::printf("%-14s", i < static_cast<long>(rows.size()) ? rows[i].c_str() : "");
    for (long k = 0; k < M.cols(); ++k) std::printf(" %12.*g", precision, M(i, k));
    std::printf("\n");
  }
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string::size_type start = 0;
  while (true) {
    const auto at = text.find(separator, start);
    parts.push_back(text.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) return parts;
    start = at + 1;
  }
}

namespace {
// The shortest text that reads back as x: a limit in a message as it was written (1e-20, 2147483647).
std::string shortest(double x) {
  for (int digits = 1; digits < 17; ++digits) {
    const std::string text = format_number(x, digits);
    if (std::stod(text) == x) return text;
  }
  return format_number(x, 17);
}
}  // namespace

std::string default_text(double x) {
  // shortest() is %g, which signs and pads the exponent ("1e-07", "1e+20"); a default reads as typed.
  const std::string text = shortest(x);
  const auto e = text.find('e');
  if (e == std::string::npos) return text;
  const bool negative = text[e + 1] == '-';
  const auto digits = text.find_first_not_of("+-0", e + 1);
  return text.substr(0, e + 1) + (negative ? "-" : "") + (digits == std::string::npos ? "0" : text.substr(digits));
}

std::string number_error(const std::string& text, const NumberRange& range) {
  double x = NAN;
  try {
    size_t used = 0;
    x = std::stod(text, &used);
    if (used != text.size()) x = NAN;
  } catch (const std::out_of_range&) {
    // std::stod refuses with out_of_range what strtod reads with ERANGE: beyond ±1.8e308, or so
    // small that it is subnormal or 0 (1e-320, 1e-400).
    const double y = std::strtod(text.c_str(), nullptr);
    if (std::isfinite(y))
      return "'" + text + "' is too small for a double (below 2.2e-308 in magnitude; use 0 for zero)";
    return "'" + text + "' is beyond double's range (±1.8e308)";
  } catch (const std::exception&) {
    // std::stod refuses "" and "x" with invalid_argument.
  }
  if (!std::isfinite(x)) return "'" + text + "' is not a finite number";
  if (range.integer && (x != std::floor(x) || std::abs(x) > 9007199254740992.0))
    return "must be an integer of at most 2^53 (got " + text + ")";
  if (range.above_min && !(x > range.min))
    return range.min == 0 ? "must be positive (got " + text + ")"
                          : "must be above " + shortest(range.min) + " (got " + text + ")";
  if (x < range.min) return "must be at least " + shortest(range.min) + " (got " + text + ")";
  if (x > range.max) return "must be at most " + shortest(range.max) + " (got " + text + ")";
  return "";
}

double parse_number(const std::string& text, const std::string& option, const NumberRange& range) {
  const std::string why = number_error(text, range);
  if (!why.empty()) throw InvalidArgument(option + ": " + why);
  return std::stod(text);
}

std::vector<double> parse_list(const std::string& text, const std::string& option, const NumberRange& range) {
  if (text.empty()) throw InvalidArgument(option + ": empty list");
  std::vector<double> v;
  for (const std::string& item : split(text, ',')) {
    if (item.empty()) throw InvalidArgument(option + ": an empty item in the list '" + text + "'");
    const std::string why = number_error(item, range);
    if (!why.empty()) throw InvalidArgument(option + ": " + why + " in the list '" + text + "'");
    v.push_back(std::stod(item));
  }
  return v;
}

namespace {
// A check that only refuses: CLI11 prefixes its message with the option's name (exit 2).
CLI::Validator refusing(std::function<std::string(const std::string&)> why) {
  return CLI::Validator([why](std::string& text) { return why(text); }, "");
}
}  // namespace

CLI::Option* add_number_option(CLI::App* command, const std::string& name, std::string& text, const std::string& help) {
  return command->add_option(name, text, help)
      ->check(refusing([](const std::string& t) { return number_error(t); }))
      ->type_name("NUMBER");
}

CLI::Option* add_list_option(CLI::App* command, const std::string& name, std::string& text, const std::string& help) {
  return command->add_option(name, text, help)
      ->check(refusing([](const std::string& t) {
        try {
          parse_list(t, "");
          return std::string();
        } catch (const InvalidArgument& e) {
          return std::string(e.what()).substr(2);  // without the empty option's ": "
        }
      }))
      ->type_name("LIST");
}

CLI::Validator number_check(const NumberRange& range) {
  return CLI::Validator(
      [range](std::string& text) {
        std::string why = number_error(text, range);
        // The text CLI11 converts next: parse_number's value, written so that it reads back exactly.
        if (why.empty()) text = format_number(std::stod(text), 17);
        return why;
      },
      "");
}

void refuse_empty_values(CLI::App& app) {
  for (CLI::Option* o : app.get_options())
    if (o->get_type_size_min() > 0)
      o->check(refusing([](const std::string& t) { return t.empty() ? std::string("the value is empty") : ""; }));
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) refuse_empty_values(*sub);
}

gait::StepGrid parse_ssp_and_step(const std::string& ssp, const std::string& step) {
  const double tf = parse_number(ssp, "--ssp", kPositive);
  if (tf < kMinSsp || tf > kMaxSsp)
    throw InvalidArgument("--ssp: t_f = " + ssp + " s lies outside [" + format_number(kMinSsp) + ", " +
                          format_number(kMaxSsp) + "] s, the SSPs the command line takes");
  const double dt = parse_number(step, "--step", kPositive);
  if (dt < kMinStep)
    throw InvalidArgument("--step: Δ = " + step + " s is below " + format_number(kMinStep) +
                          " s, the shortest regulator step the command line takes");
  return gait::make_step_grid(tf, dt, "--step");
}

double parse_gait_time(const std::string& text, const std::string& option, const gait::StepGrid& grid) {
  const double t = parse_number(text, option);
  if (t < 0 || t > grid.duration)
    throw InvalidArgument(option + ": " + text + " s lies outside the SSP [0, " + format_number(grid.duration) + "] s");
  return t;
}

void check_input_file(const std::string& path, const std::string& option) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InvalidArgument(option + ": " + path + " does not exist");
  if (fs::is_directory(path, ec)) throw InvalidArgument(option + ": " + path + " is a directory, not a file");
  if (!std::ifstream(path)) throw InvalidArgument(option + ": " + path + " cannot be opened: " + std::strerror(errno));
}

void add_model_options(CLI::App* c, std::string& model, std::string& model_file, std::string& model_lib) {
  CLI::Option* name = c->add_option("--model", model, "compiled model (see `bipedlqr summary`)")->capture_default_str();
  CLI::Option* file = c->add_option("--model-file", model_file,
                                    "link table (TOML) of your own model: generated and compiled into a cached model "
                                    "library on first use (README, \"Your own model\")");
  CLI::Option* lib =
      c->add_option("--model-lib", model_lib, "model library built by bipedlqr_add_model_library (a shared object)");
  file->excludes(name)->excludes(lib);
  lib->excludes(name);
}

void resolve_model_source(std::string& model, const std::string& model_file, const std::string& model_lib) {
  if (!model_file.empty()) {
    ModelBuildOptions o;
    o.progress = [](const std::string& line) {
      if (!errors_left_to_root()) std::cerr << "bipedlqr: " << line << "\n";  // under mpirun: rank 0's notes only
    };
    try {
      const ModelLibraryBuild b = build_model_library(model_file, o);
      try {
        model = load_model_library(b.library).name;
      } catch (const InvalidArgument& e) {
        if (b.built) throw;
        // A cached library that passes its check but does not load (left by another version, say)
        // is rebuilt once.
        o.progress(std::string("the cached library does not load (") + e.what() + ")");
        o.rebuild = true;
        std::error_code ec;
        o.rebuild_since = std::filesystem::last_write_time(b.entry + "/manifest", ec);
        model = load_model_library(build_model_library(model_file, o).library).name;
      }
    } catch (const InvalidArgument& e) {
      throw InvalidArgument("--model-file: " + std::string(e.what()));
    }
  } else if (!model_lib.empty()) {
    try {
      model = load_model_library(model_lib).name;
    } catch (const InvalidArgument& e) {
      throw InvalidArgument("--model-lib: " + std::string(e.what()));
    }
  }
}

gait::GaitConditions gait_conditions_for(const Model& model, const std::string& phase, const std::string& gait_file) {
  const Variant& v = find_variant(model, phase);
  const std::vector<std::string> coordinates(v.coordinate_names, v.coordinate_names + v.num_q);
  if (!gait_file.empty()) {
    try {
      const gait::GaitFile f = gait::read_gait_file(gait_file);
      // A designed gait's periodicity and margins hold for the model it was designed on only.
      if (f.design && !f.design->model.empty() && f.design->model != model.name)
        throw InvalidArgument(gait_file + ": the gait was designed for model " + f.design->model +
                              " ([design] model), not " + model.name +
                              "; design one for it with `bipedlqr gait design --model " + model.name + "`");
      return gait::gait_for_phase(f, phase, coordinates);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(std::string("--gait: ") + e.what());
    }
  }
  try {
    return thesis::gait_conditions(model, phase);
  } catch (const InvalidArgument& e) {
    const bool compiled = std::any_of(models().begin(), models().end(), [&](const Model* m) { return m == &model; });
    throw InvalidArgument(std::string(e.what()) +
                          "; give the model's gait with --gait FILE (in a tune scenario: "
                          "gait=FILE; bipedlqr gait " +
                          (compiled ? "--model " + std::string(model.name) : std::string("--model-file TABLE")) +
                          " --write-template FILE writes one to start from)");
  }
}

std::optional<gait::GaitConditions> next_gait_conditions_for(const Model& model, const std::string& phase,
                                                             const std::string& gait_file) {
  if (gait_file.empty()) return std::nullopt;
  const Variant& v = find_variant(model, phase);
  if (!v.touchdown_phase) return std::nullopt;
  try {
    const gait::GaitFile f = gait::read_gait_file(gait_file);
    if (!f.next) return std::nullopt;
    const Variant& next = find_variant(model, v.touchdown_phase);
    return gait::gait_for_phase(f, next.name, {next.coordinate_names, next.coordinate_names + next.num_q});
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("--gait: ") + e.what());
  }
}

std::string ssp_for_gait(const gait::GaitConditions& gait, const std::string& ssp, bool ssp_given) {
  if (!gait.is_bezier()) return ssp;
  if (!ssp_given) return format_number(gait.duration, 17);
  const double t = parse_number(ssp, "--ssp");
  if (std::abs(t - gait.duration) > 1e-12 * gait.duration)
    throw InvalidArgument("--ssp: " + ssp + " s, but the --gait file's gait was designed for t_f = " +
                          format_number(gait.duration) + " s (its duration_s): leave --ssp out, or design a gait for " +
                          ssp + " s with `bipedlqr gait design --duration " + ssp + "`");
  return ssp;
}

}  // namespace bipedlqr::cli
