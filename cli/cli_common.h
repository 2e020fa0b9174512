// Helpers shared by the bipedlqr subcommands: JSON of matrices, input files, output paths checked
// before the work, number lists, model lookup.
//
// Exit statuses (cli/main.cpp maps the library's errors to them, and only there):
//   0 success; 1 an internal error; 2 bad input: an option, a value, an input file, an output path
//   that cannot be written; 3 a numerical refusal (no stabilizing solution); 130 interrupted
//   (Ctrl-C) after the partial results were written.
#pragma once

#include <complex>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "runtime/gait/gait_samples.h"
#include "runtime/model/model_registry.h"

namespace bipedlqr::cli {

using nlohmann::json;

inline constexpr int kExitInterrupted = 130;

/// A subcommand: its CLI11 node and what it does once parsed; run() returns the exit status.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

json to_json(const Eigen::MatrixXd& M);   ///< nested row-major lists (report::json_matrix; non-finite: null)
json to_json(const Eigen::VectorXd& v);   ///< a list (report::json_vector)
json to_json(const Eigen::VectorXcd& v);  ///< a list of [re, im] pairs

/// A whole input file, or standard input for "-". Throws InvalidArgument naming `option` and the path.
std::string read_input(const std::string& path, const std::string& option);

/// Refuses, before any work, an output file that cannot be written: an empty path, a directory, a
/// parent directory that is missing or not writable. Throws InvalidArgument naming `option`.
void check_output_file(const std::string& path, const std::string& option);
/// Refuses, before any work (a --model-file build), an input file that does not exist, is a
/// directory or cannot be opened. Throws InvalidArgument naming the option and the reason.
void check_input_file(const std::string& path, const std::string& option);
/// Refuses, before any work, an output directory that cannot be made or replaced as a whole
/// (report::OutputSet): a path that is a file, a directory holding files of no earlier set
/// (report::output_set_refusal), one whose parent, or nearest existing ancestor, is not a writable
/// directory. Creates nothing.
void check_output_directory(const std::string& directory, const std::string& option);
/// Writes atomically (report::write_file_atomic); throws IoError naming the path.
void write_file(const std::string& path, const std::string& content);

/// Prints a matrix with row and column labels.
void print_matrix(const std::string& title, const Eigen::MatrixXd& M, const std::vector<std::string>& rows,
                  const std::vector<std::string>& cols, int precision = 4);

/// What a numeric value accepts beyond being one finite number: [min, max] (min excluded with
/// above_min), and a whole number if `integer` (|x| ≤ 2⁵³, where doubles hold every integer).
struct NumberRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool above_min = false;
  bool integer = false;
};
inline constexpr NumberRange kAnyNumber{};
inline constexpr NumberRange kPositive{0, std::numeric_limits<double>::infinity(), true};
inline constexpr NumberRange kNonNegative{0, std::numeric_limits<double>::infinity()};
/// A weight of R (γ, --gammas, --r-diag): within 10^±20, the range tune searches
/// (tune::kMaxLog10Weight). Beyond it the CARE of Q = I is not solved in double (γ = 1e-30: the
/// Hamiltonian's eigenvalues are not resolved off the imaginary axis; 1e20: U11 is singular to
/// working precision; 1e308: R's condition is nan), so the refusal names the option instead.
inline constexpr NumberRange kWeight{1e-20, 1e20};

/// The one check of every number the command line reads: why `text` is not one finite number (the
/// whole text, as std::stod reads it; "", "nan", "inf", "1x" are not) within `range`, or "" when it
/// is. E.g. "'' is not a finite number", "must be positive (got 0)".
std::string number_error(const std::string& text, const NumberRange& range = kAnyNumber);
/// A number as a numeric option's default text (what --help prints): the shortest text that reads
/// back as x, its exponent unsigned when positive and unpadded (0.9, 1e-7, 1e20).
std::string default_text(double x);
/// One finite number within `range`. Throws InvalidArgument "<option>: <number_error>".
double parse_number(const std::string& text, const std::string& option, const NumberRange& range = kAnyNumber);
/// "1,2,3" → {1, 2, 3}: finite numbers within `range`, no empty items. Throws InvalidArgument naming
/// the option and the item.
std::vector<double> parse_list(const std::string& text, const std::string& option,
                               const NumberRange& range = kAnyNumber);
/// Splits at `separator`, keeping empty items.
std::vector<std::string> split(const std::string& text, char separator);

/// A numeric option kept as text (parsed later with parse_number or parse_list, whose range checks
/// name the option): at parse time CLI11 refuses, naming the option, a value that is not one finite
/// number (add_number_option) or a comma-separated list of them (add_list_option). Its type in
/// --help is NUMBER or LIST.
CLI::Option* add_number_option(CLI::App* command, const std::string& name, std::string& text, const std::string& help);
CLI::Option* add_list_option(CLI::App* command, const std::string& name, std::string& text, const std::string& help);
/// A numeric option read into a number: its text must pass number_error(text, range) at parse time,
/// and is then converted exactly as parse_number reads it (so "1e3" is 1000 for an int). Its type in
/// --help is NUMBER or INTEGER; an option of CLI11's own INT, UINT or FLOAT type would skip the check
/// (tests/cli refuses any).
CLI::Validator number_check(const NumberRange& range);
template <class T>
CLI::Option* add_number_option(CLI::App* command, const std::string& name, T& value, const std::string& help,
                               NumberRange range) {
  static_assert(std::is_arithmetic_v<T>, "a numeric option");
  if (std::is_integral_v<T>) {
    range.integer = true;
    range.min = std::max(range.min, static_cast<double>(std::numeric_limits<T>::lowest()));
    // Bounded by 2⁵³ anyway; a 64-bit limit as a double would round above the type's maximum.
    if (sizeof(T) < 8) range.max = std::min(range.max, static_cast<double>(std::numeric_limits<T>::max()));
  }
  return command->add_option(name, value, help)
      ->transform(number_check(range))
      ->type_name(std::is_integral_v<T> ? "INTEGER" : "NUMBER");
}
/// Refuses an empty value ('') for every option of `app` and its subcommands that takes one: an
/// empty text is never a value (it used to read as "no limit", "no fault" or 0).
void refuse_empty_values(CLI::App& app);

/// The command line's range of t_f (--ssp) and Δ (--step), s. t_f: the thesis' SSPs are 0.9 and
/// 1.8 s; the gait's accelerations grow as 1/t_f², passing 10⁴ rad/s² below 10 ms (and overflowing at
/// 10⁻³⁰⁰ s), and RK4 at its default step 10⁻⁴ s needs 10⁵ steps over 10 s, well within a run's
/// budget (kMaxRunSteps). Δ: a regulator step of 10⁻⁴ s is a 10 kHz sample rate, faster than any
/// servo loop and equal to RK4's default step. At most gait::kMaxStepCount steps either way.
inline constexpr double kMinSsp = 0.01, kMaxSsp = 10, kMinStep = 1e-4;
/// --ssp and --step checked: t_f within [kMinSsp, kMaxSsp], Δ ≥ kMinStep dividing t_f into at most
/// gait::kMaxStepCount steps. Throws InvalidArgument naming the option and the values.
gait::StepGrid parse_ssp_and_step(const std::string& ssp, const std::string& step);
/// A time of the gait (--at, a --schedule entry, a --fault time) within [0, t_f]. Throws
/// InvalidArgument naming the option.
double parse_gait_time(const std::string& text, const std::string& option, const gait::StepGrid& grid);

/// Adds --model NAME (a compiled model; `model` holds the default), --model-file TABLE (a link table,
/// built into a cached model library on first use) and --model-lib LIB (a model library from
/// bipedlqr_add_model_library): at most one of them.
void add_model_options(CLI::App* command, std::string& model, std::string& model_file, std::string& model_lib);
/// Loads the model --model-file or --model-lib names (runtime/model/model_cache.h, model_library.h;
/// the build's progress on stderr) and sets `model` to its name; does nothing when neither is
/// given. Throws InvalidArgument naming the option and the cause.
void resolve_model_source(std::string& model, const std::string& model_file, const std::string& model_lib);

/// The gait conditions of `phase` on the model's coordinates: from the gait file `gait_file`
/// (--gait; runtime/gait/gait_file.h) when given, else the thesis' Table 4, which fits the thesis'
/// joint names only (a model with others is told to give --gait). Throws InvalidArgument naming
/// --gait and the file, or IoError when the file cannot be read.
gait::GaitConditions gait_conditions_for(const Model& model, const std::string& phase, const std::string& gait_file);
/// A gait file's other step when it has one ([next]: a limping gait of two different steps), in
/// the coordinates of `phase`'s touchdown phase; unset for the thesis' gait and for a file whose
/// other step is the mirror. Throws InvalidArgument as gait_conditions_for.
std::optional<gait::GaitConditions> next_gait_conditions_for(const Model& model, const std::string& phase,
                                                             const std::string& gait_file);
/// The --ssp text for a gait: a designed (Bézier) gait fixes t_f, so the duration it was designed
/// for is the default and another --ssp given on the command line is refused; a cubic gait takes
/// `ssp` as it is. Throws InvalidArgument naming --ssp.
std::string ssp_for_gait(const gait::GaitConditions& gait, const std::string& ssp, bool ssp_given);

}  // namespace bipedlqr::cli
