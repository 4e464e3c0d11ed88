// The paper's numerical analysis (Section 5): its cases, the comparison of our
// Table 2 with the published one, and the qualitative conclusions, each judged
// reproduced or not from the numbers.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "coopnav/sim/batch.hpp"
#include "coopnav/sim/scenario.hpp"

namespace coopnav::sim {

// Case names, in the order the paper presents them; each is
// <scenario_dir>/paper/<name>.yaml.
const std::vector<std::string>& paper_case_names();
// The six Table 2 rows, in the paper's row order.
const std::vector<std::string>& table2_case_names();

struct CaseResult {
  Scenario scenario;
  MonteCarloResult mc;
};

struct Verdict {
  std::string claim;
  bool reproduced = false;
  std::string evidence;  // the numbers behind the verdict
};

// Judges the Section 5 conclusions from the case results (missing cases: not reproduced).
std::vector<Verdict> judge_conclusions(const std::map<std::string, CaseResult>& results);

// Ratio test of Table 2: every RMS cell of the cooperative filter within `factor` of the paper.
Verdict judge_table2(const std::map<std::string, CaseResult>& results, double factor = 2.0);

// report.md: our Table 2 beside the paper's, the figure of each case, the verdicts.
std::string paper_report_markdown(const std::map<std::string, CaseResult>& results,
                                  const std::vector<Verdict>& verdicts, int runs, const std::string& command);

}  // namespace coopnav::sim
