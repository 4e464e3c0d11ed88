// The Section 5 verdicts follow the numbers: a result set built to satisfy a claim
// is judged reproduced, the same set with the trend reversed is not.
#include <gtest/gtest.h>

#include "coopnav/sim/paper.hpp"

namespace coopnav::sim {
namespace {

CaseResult with_coop(const Eigen::Vector3d& acc_rms, const Eigen::Vector3d& att_rms) {
  CaseResult c;
  c.mc.coop.mean.acc_bias_mps2.rms = acc_rms;
  c.mc.coop.mean.att_deg.rms = att_rms;
  c.mc.coop.mean.gyro_bias_radps.rms = Eigen::Vector3d::Constant(1.5e-5);
  c.mc.nocoop.mean.acc_bias_mps2.rms = Eigen::Vector3d(3e-2, 3e-2, 1e-3);
  c.mc.nocoop.mean.att_deg.rms = Eigen::Vector3d(2.0, 0.1, 0.1);
  return c;
}

const Verdict& find(const std::vector<Verdict>& v, const std::string& start) {
  for (const auto& x : v) {
    if (x.claim.rfind(start, 0) == 0) return x;
  }
  throw std::runtime_error("no verdict starting with " + start);
}

TEST(PaperJudgement, DeltaChiTrendIsJudgedFromTheNumbers) {
  std::map<std::string, CaseResult> r;
  r["mu0_dchi70_r100"] = with_coop({4.2e-3, 3.6e-3, 0.4e-3}, {0.04, 0.07, 0.08});
  r["mu0_dchi20_r100"] = with_coop({3.5e-3, 8.7e-3, 0.4e-3}, {0.04, 0.06, 0.11});
  EXPECT_TRUE(find(judge_conclusions(r), "Reducing delta-chi from 70 to 20 deg (r100)").reproduced);
  std::swap(r["mu0_dchi70_r100"], r["mu0_dchi20_r100"]);
  EXPECT_FALSE(find(judge_conclusions(r), "Reducing delta-chi from 70 to 20 deg (r100)").reproduced);
}

TEST(PaperJudgement, MissingCasesAreNotReproduced) {
  const std::map<std::string, CaseResult> none;
  for (const Verdict& v : judge_conclusions(none)) EXPECT_FALSE(v.reproduced) << v.claim;
  EXPECT_FALSE(judge_table2(none).reproduced);
}

TEST(PaperJudgement, Table2FactorOfTwo) {
  std::map<std::string, CaseResult> r;
  for (const std::string& name : table2_case_names()) {
    CaseResult c = with_coop({4e-3, 4e-3, 0.4e-3}, {0.05, 0.07, 0.09});
    c.scenario.reference.acc_bias_rms_mps2 = Eigen::Vector3d(4e-3, 4e-3, 0.4e-3);
    c.scenario.reference.gyro_bias_rms_radps = Eigen::Vector3d::Constant(1.5e-5);
    c.scenario.reference.att_rms_deg = Eigen::Vector3d(0.05, 0.07, 0.09);
    r[name] = c;
  }
  EXPECT_TRUE(judge_table2(r).reproduced);
  r["mu0_dchi20_r40"].mc.coop.mean.att_deg.rms.x() = 0.2;  // four times the paper
  const Verdict v = judge_table2(r);
  EXPECT_FALSE(v.reproduced);
  EXPECT_NE(v.evidence.find("mu0_dchi20_r40 cell att(1)"), std::string::npos);
}

}  // namespace
}  // namespace coopnav::sim
