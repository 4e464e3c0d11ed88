// coopnav paper: every numerical case of the paper's Section 5, each case's
// summary.json in DIR/<case>/, and DIR/report.md with Table 2 beside the paper's
// and the Section 5 conclusions judged from the numbers.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "commands.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/sim/data_dir.hpp"
#include "coopnav/sim/paper.hpp"
#include "coopnav/sim/report.hpp"
#include "coopnav/sim/sensors.hpp"

namespace coopnav::cli {

void add_paper_command(CLI::App& app, Registry& registry) {
  struct Options {
    std::string out = "out/paper", scenarios = (sim::data_dir() / "sim" / "scenarios").string();
    int runs = 10, threads = 0;
    double duration_s = 0.0;
    std::vector<std::string> only;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("paper", "reproduce every numerical case of the paper's Section 5");
  cmd->add_option("--runs", opt->runs, "Monte Carlo runs per case")->check(CLI::Range(1, 10000));
  cmd->add_option("--out", opt->out, "output folder (DIR/<case>/summary.json, DIR/report.md)");
  cmd->add_option("--scenarios", opt->scenarios, "scenario folder holding paper/*.yaml")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--duration", opt->duration_s, "shorten every case to this many seconds")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", opt->threads, "worker threads (0: all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--case", opt->only, "run only these cases (repeatable)");
  cmd->callback([opt, &registry] {
    registry.action = [opt] {
      try {
        std::map<std::string, sim::CaseResult> results;
        std::map<std::string, std::unique_ptr<gnss::NavigationData>> navs;
        sim::RunOptions run_opt;
        run_opt.duration_s = opt->duration_s;
        const auto& names = sim::paper_case_names();
        int index = 0;
        for (const std::string& name : names) {
          ++index;
          if (!opt->only.empty() && std::find(opt->only.begin(), opt->only.end(), name) == opt->only.end())
            continue;
          sim::CaseResult c;
          c.scenario = sim::load_scenario(opt->scenarios + "/paper/" + name + ".yaml");
          const std::string nav_file = sim::resolve_nav_file(c.scenario.gnss.nav_file);
          if (!navs.count(nav_file))
            navs[nav_file] =
                std::make_unique<gnss::NavigationData>(gnss::NavigationData::from_rinex(nav_file));
          c.mc = sim::run_monte_carlo(c.scenario, *navs[nav_file], opt->runs, run_opt, opt->threads);
          sim::write_batch_outputs(c.scenario, c.mc, run_opt, opt->out + "/" + name);
          const auto& e = c.mc.coop.mean;
          std::printf(
              "paper: [%2d/%zu] %-34s %.1f s  coop acc RMS [%.1e %.1e %.1e]  att RMS [%.3f %.3f %.3f] deg\n",
              index, names.size(), name.c_str(), c.mc.wall_time_s, e.acc_bias_mps2.rms.x(),
              e.acc_bias_mps2.rms.y(), e.acc_bias_mps2.rms.z(), e.att_deg.rms.x(), e.att_deg.rms.y(),
              e.att_deg.rms.z());
          std::fflush(stdout);
          results.emplace(name, std::move(c));
        }
        std::vector<sim::Verdict> verdicts;
        verdicts.push_back(sim::judge_table2(results));
        for (auto& v : sim::judge_conclusions(results)) verdicts.push_back(std::move(v));
        std::string command = "coopnav paper --runs " + std::to_string(opt->runs);
        if (opt->duration_s > 0) command += " --duration " + std::to_string(opt->duration_s);
        std::ofstream(opt->out + "/report.md")
            << sim::paper_report_markdown(results, verdicts, opt->runs, command);
        int reproduced = 0;
        for (const auto& v : verdicts) {
          reproduced += v.reproduced ? 1 : 0;
          std::printf("paper: %-15s %s\n", v.reproduced ? "reproduced" : "NOT reproduced", v.claim.c_str());
        }
        std::printf("paper: %d of %zu checks reproduced; report in %s/report.md\n", reproduced,
                    verdicts.size(), opt->out.c_str());
        return 0;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "paper: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
