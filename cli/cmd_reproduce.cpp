// bipedlqr reproduce: the thesis' experimental programme (runtime/preset/thesis_study.h) rendered as
// Markdown on stdout and, with JSON, CSV and SVG files, in --out; progress on stderr.
#include <cstdio>
#include <iostream>

#include "cli/cli_common.h"
#include "cli/reproduce_report.h"
#include "runtime/report/output_set.h"

namespace bipedlqr::cli {

Command add_reproduce_command(CLI::App& root) {
  auto out = std::make_shared<std::string>("reproduce");
  auto as_json = std::make_shared<bool>(false);
  auto quick = std::make_shared<bool>(false);
  CLI::App* c =
      root.add_subcommand("reproduce", "the thesis' whole experimental programme (chapter 4) on the default model");
  c->add_option("--out", *out, "output directory (report.md, reproduce.json, CSV, SVG)")->capture_default_str();
  c->add_flag("--json", *as_json, "print the JSON summary instead of the Markdown report");
  c->add_flag("--quick", *quick, "a reduced set of stages (for tests)");
  return {c, [out, as_json, quick] {
            check_output_directory(*out, "--out");  // before the work, not after it
            thesis::StudyOptions o;
            o.quick = *quick;
            o.on_section = [](const std::string& name, double seconds) {
              std::fprintf(stderr, "reproduce: %-64s %7.3f s\n", name.c_str(), seconds);
            };
            const ReproduceReport report = render_reproduce(thesis::run_thesis_study(o));
            report::OutputSet files(*out);
            for (const auto& [name, content] : report.files) files.write(name, content);
            files.write("reproduce.json", report.json.dump(2) + "\n");
            files.write("report.md", report.markdown);
            files.commit();
            if (*as_json)
              std::cout << report.json.dump(2) << "\n";
            else
              std::cout << report.markdown;
            return 0;
          }};
}

}  // namespace bipedlqr::cli
