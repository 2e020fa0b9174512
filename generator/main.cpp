// bipedgen: reads a link table, derives the Euler–Lagrange dynamics of each support phase
// symbolically and writes flat C++ kernels for every requested variant, plus a registry.
// Nothing is written unless every variant was generated; the output directory is replaced as a
// whole (generator/output_dir.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "generator/dynamics/relabelling.h"
#include "generator/dynamics/support_phase.h"
#include "generator/emit/emit_util.h"
#include "generator/emit/kernel_emitter.h"
#include "generator/emit/registry_emitter.h"
#include "generator/model/link_table.h"
#include "generator/output_dir.h"
#include "generator/run_monitor.h"

namespace fs = std::filesystem;
using namespace bipedlqr::gen;

namespace {

std::vector<std::string> split_csv(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  return out;
}

// One variant to emit, and how messages name the source of its name.
struct Planned {
  VariantSpec spec;
  std::string origin;
};

// What the options ask for besides the table.
struct Request {
  bool single_joint_variants = true;
  std::vector<std::string> passive;  // an extra passive set (empty: none)
  bool locked = false;
  std::string passive_option;  // as given, for messages
};

// The variants of the support phase standing on feet[foot], in emission order: its full model,
// every single-joint free then locked variant over `coordinates` (in that order), then the
// --passive set's unless it is one of those. Names are made by generator/model/output_names.h only.
std::vector<Planned> plan_phase(const LinkTable& table, int foot, const std::vector<std::string>& coordinates,
                                const Request& request) {
  const std::string phase = phase_name(table.feet[foot].name);
  std::vector<Planned> plan{{{phase, foot, VariantKind::full, {}},
                             "the full model of foot '" + table.feet[foot].name + "' (" + table.file + ":" +
                                 std::to_string(table.feet[foot].line) + ")"}};
  if (request.single_joint_variants)
    for (bool locked : {false, true})
      for (const std::string& j : coordinates)
        plan.push_back(
            {{passive_variant_name(phase, locked, {j}), foot, locked ? VariantKind::locked : VariantKind::free, {j}},
             std::string("the ") + (locked ? "locked" : "free") + " variant of joint '" + j + "' in the " + phase +
                 " support phase"});
  if (!request.passive.empty()) {
    const VariantKind kind = request.locked ? VariantKind::locked : VariantKind::free;
    const bool again = std::any_of(plan.begin(), plan.end(), [&](const Planned& p) {
      return p.spec.kind == kind && p.spec.passive == request.passive;
    });
    if (!again)
      plan.push_back({{passive_variant_name(phase, request.locked, request.passive), foot, kind, request.passive},
                      "--passive " + request.passive_option + (request.locked ? " --locked" : "") + " in the " + phase +
                          " support phase"});
  }
  return plan;
}

// The coordinates of the phase standing on feet[foot] as a set, in table order (the derivation
// orders them): every link's joint and that foot's ankle.
std::vector<std::string> phase_joints(const LinkTable& table, int foot) {
  std::vector<std::string> joints;
  for (const Link& L : table.links)
    if (!L.joint.empty()) joints.push_back(L.joint);
  joints.push_back(table.feet[foot].ankle);
  return joints;
}

std::vector<std::string> names_of(const std::vector<Planned>& plan) {
  std::vector<std::string> names;
  for (const Planned& p : plan) names.push_back(p.spec.name);
  std::sort(names.begin(), names.end());
  return names;
}

// A limit option's value: one finite number, positive (or non-negative). CLI11's own range checks
// let nan through and print their bound with 300 digits.
CLI::Validator finite_number(bool positive) {
  return CLI::Validator(
      [positive](std::string& text) -> std::string {
        double x = 0;
        std::size_t used = 0;
        try {
          x = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size() || !std::isfinite(x) || (positive ? !(x > 0) : x < 0))
          return "'" + text + "' is not a finite " + (positive ? "positive" : "non-negative") + " number";
        return "";
      },
      positive ? "POSITIVE" : "NON-NEGATIVE");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bipedgen: symbolic Euler–Lagrange dynamics of a planar biped, emitted as flat C++ kernels"};
  std::string model_path, out_dir, phase_sel = "all", passive_csv, expect_csv, label, namespace_id;
  bool locked = false, no_single = false, symbolic = false, quiet = false, libm_trig = false, library_entry = false;
  int jobs = 0;
  RunMonitor::Options watch;
  app.add_option("--model", model_path, "link table (TOML)")->required();
  app.add_option("--out", out_dir, "output directory")->required();
  app.add_option("--phase", phase_sel, "support phase: a foot name (e.g. right, left) or all")->capture_default_str();
  app.add_option("--passive", passive_csv,
                 "comma-separated joints of an extra passive-joint variant (free unless --locked)");
  app.add_flag("--locked", locked, "the --passive joints are locked at a run-time angle instead of swinging free");
  app.add_flag("--no-single-joint-variants", no_single,
               "emit only the full model (plus --passive), not every single-joint free and locked variant");
  app.add_flag("--symbolic-parameters", symbolic, "keep link parameters as a run-time array instead of numbers");
  app.add_option("--expect", expect_csv,
                 "comma-separated variant names that must be exactly the ones emitted (build check)");
  app.add_option("--label", label, "how the banner names the link table (default: its file name)");
  app.add_option("--namespace", namespace_id,
                 "the code's namespace is bipedlqr::generated::NAME (default: the model's name), e.g. to link two "
                 "generations of one model into one program");
  app.add_flag("--libm-trig", libm_trig,
               "sin_cos.h calls std::sin / std::cos for double too, instead of its inline evaluation (<= 1.25 ulp)");
  app.add_flag("--library-entry", library_entry,
               "also write library_entry.cpp, the extern \"C\" entry points of a shared-object model library "
               "(bipedlqr --model-lib)");
  app.add_flag("--quiet", quiet, "print nothing on success, and no progress");
  app.add_option("--jobs", jobs, "threads to emit the variants on (0: one per hardware thread); the output is the same")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  app.add_option("--max-seconds", watch.max_seconds,
                 "stop, writing nothing, when generation has taken this long (checked between phases and variants; "
                 "a step that outlasts it ends the run)")
      ->check(finite_number(true))
      ->capture_default_str();
  app.add_option("--max-memory-mb", watch.max_memory_mb,
                 "stop, writing nothing, when bipedgen's resident memory passes this many MiB (sampled 4 times a "
                 "second)")
      ->check(finite_number(true))
      ->capture_default_str();
  app.add_option("--progress-after", watch.progress_after,
                 "report each phase and variant on stderr once generation has taken this long")
      ->check(finite_number(false))
      ->capture_default_str();
  app.set_version_flag("--version", std::string("bipedgen ") + kGeneratorVersion);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "bipedgen: " << e.what() << "\n";
    return 2;
  }

  // A file-size limit (ulimit -f) is then a write that fails, which bipedgen cleans up after,
  // instead of a signal that ends it mid-write.
  std::signal(SIGXFSZ, SIG_IGN);
  const auto t0 = std::chrono::steady_clock::now();
  watch.quiet = quiet;
  RunMonitor monitor(watch);
  auto stopped = [&] {
    const std::string why = monitor.stop_message();
    std::cerr << "bipedgen: " << why << "\n";
    return 3;
  };
  try {
    if (!monitor.step("reading the link table " + model_path)) return stopped();
    LinkTable table = read_link_table(model_path);
    check_model_size(table);          // before any derivation work
    const OutputDir output(out_dir);  // checked before any work
    EmitOptions opt;
    opt.symbolic_parameters = symbolic;
    opt.link_table_label = label.empty() ? fs::path(model_path).filename().string() : label;
    opt.trig = libm_trig ? TrigImplementation::libm : TrigImplementation::inline_table;
    if (!namespace_id.empty()) {
      if (const std::string why = identifier_problem(namespace_id); !why.empty()) {
        std::cerr << "bipedgen: --namespace: '" << namespace_id << "' " << why << "\n";
        return 2;
      }
      opt.model_namespace = namespace_id;
    }

    std::vector<int> feet;
    for (int f = 0; f < 2; ++f)
      if (phase_sel == "all" || phase_sel == table.feet[f].name) feet.push_back(f);
    if (feet.empty()) {
      std::cerr << "bipedgen: --phase: '" << phase_sel << "' is neither 'all' nor a foot of " << model_path << " ("
                << table.feet[0].name << ", " << table.feet[1].name << ")\n";
      return 2;
    }
    std::vector<std::string> passive = split_csv(passive_csv);
    if (!passive_csv.empty() && (passive_csv.back() == ',' || std::count(passive.begin(), passive.end(), "") > 0)) {
      std::cerr << "bipedgen: --passive: '" << passive_csv << "' holds an empty joint name\n";
      return 2;
    }
    if (locked && passive.empty()) {
      std::cerr << "bipedgen: --locked needs --passive\n";
      return 2;
    }

    // Every output name first, so that a clash or an ambiguity is refused before any work. The
    // table's own names were checked when it was read (the default variants cannot clash), so a
    // clash here involves --passive.
    const Request request{!no_single, passive, locked, passive_csv};
    OutputNames names;
    size_t total = 0;
    for (int f : feet)
      for (const Planned& p : plan_phase(table, f, phase_joints(table, f), request)) {
        if (const std::string why = names.add_variant(p.spec.name, p.origin); !why.empty()) {
          std::cerr << "bipedgen: --passive: " << why << "\n";
          return 2;
        }
        ++total;
      }

    std::vector<EmittedVariant> variants;
    size_t started = 0;
    std::vector<std::pair<std::string, long>> phase_ms;
    for (int f : feet) {
      const auto tp = std::chrono::steady_clock::now();
      if (!monitor.step("deriving the " + phase_name(table.feet[f].name) + " support phase (phase " +
                        std::to_string(phase_ms.size() + 1) + " of " + std::to_string(feet.size()) + ")"))
        return stopped();
      SupportPhase phase = derive_support_phase(table, f);
      // The same names as planned, in the order of the phase's coordinates.
      const std::vector<Planned> plan = plan_phase(table, f, phase.coordinates, request);
      if (phase.name != phase_name(table.feet[f].name) ||
          names_of(plan) != names_of(plan_phase(table, f, phase_joints(table, f), request)))
        throw std::logic_error("the derived " + phase.name + " support phase differs from the planned one");
      std::vector<VariantSpec> specs;
      for (const Planned& p : plan) specs.push_back(p.spec);
      // Numbered in the order the variants start (on --jobs threads, not the order of the plan).
      const auto starting = [&](const VariantSpec& spec) {
        return monitor.step("emitting " + spec.name + " (variant " + std::to_string(++started) + " of " +
                            std::to_string(total) + ")");
      };
      try {
        std::optional<std::vector<EmittedVariant>> emitted = emit_variants(table, phase, specs, opt, jobs, starting);
        if (!emitted) return stopped();
        // The touchdown relabelling into the other phase, which need not be emitted in this run.
        const std::vector<int> relabel = relabelling(phase, phase_tree(table, 1 - f));
        for (EmittedVariant& v : *emitted) {
          v.touchdown_phase = phase_name(table.feet[1 - f].name);
          if (v.spec.kind != VariantKind::locked) v.touchdown_relabel = relabel;
          variants.push_back(std::move(v));
        }
      } catch (const std::invalid_argument& e) {
        std::cerr << "bipedgen: --passive: " << e.what() << "\n";
        return 2;
      }
      phase_ms.push_back(
          {phase.name,
           static_cast<long>(
               std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - tp).count())});
    }
    if (!expect_csv.empty()) {
      std::set<std::string> want, got;
      for (const auto& v : split_csv(expect_csv)) want.insert(v);
      for (const auto& v : variants) got.insert(v.spec.name);
      if (want != got) {
        std::cerr << "bipedgen: the variants to emit differ from the build's expectation (--expect):\n";
        for (const auto& v : want)
          if (!got.count(v)) std::cerr << "  expected but not emitted: " << v << "\n";
        for (const auto& v : got)
          if (!want.count(v)) std::cerr << "  emitted but not expected: " << v << "\n";
        return 2;
      }
    }
    if (!monitor.step("emitting the registry")) return stopped();
    EmittedRegistry reg = emit_registry(table, variants, opt);
    std::vector<std::pair<std::string, std::string>> files;
    for (const auto& v : variants) {
      files.push_back({v.spec.name + ".h", v.header});
      files.push_back({v.spec.name + ".cpp", v.source});
    }
    files.push_back({"registry.h", reg.header});
    files.push_back({"registry.cpp", reg.source});
    files.push_back({"variant_registry.h", reg.types_header});
    files.push_back({"sin_cos.h", emit_sin_cos_header(model_namespace(table, opt),
                                                      comment_text("model '" + table.name + "' (link table " +
                                                                   opt.link_table_label + ")"),
                                                      opt.trig)});
    if (library_entry) files.push_back({"library_entry.cpp", emit_library_entry(table, opt)});
    monitor.finish();
    output.replace_with(files);

    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!quiet) {
      std::printf("bipedgen %s: model '%s' (%s), %zu variants in %.3f s -> %s\n", kGeneratorVersion, table.name.c_str(),
                  model_path.c_str(), variants.size(), secs, out_dir.c_str());
      for (const auto& [name, ms] : phase_ms) std::printf("  %-12s derived and emitted in %ld ms\n", name.c_str(), ms);
      std::printf("  %-34s %5s %5s  %s\n", "variant", "num_q", "num_u", "operation counts (add+mul+div+call)");
      for (const auto& v : variants) {
        std::string ops;
        for (const auto& f : v.functions) ops += f.name + "=" + std::to_string(f.ops.total()) + " ";
        std::printf("  %-34s %5d %5d  %s\n", v.spec.name.c_str(), v.num_q, v.num_u, ops.c_str());
      }
    }
  } catch (const LinkTableError& e) {
    std::cerr << "bipedgen: " << e.what() << "\n";
    return 2;
  } catch (const OutputDirError& e) {
    std::cerr << "bipedgen: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bipedgen: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
