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

// A steady-deputy case whose horizontal b_a error is `early` until t_conv and `late` after.
CaseResult steady(double t_conv, double early, double late) {
  CaseResult c;
  c.scenario.duration_s = 300.0;
  c.scenario.rms_from_s = 60.0;
  RunResult run;
  for (double t = 0.1; t <= 300.0; t += 0.1) {
    SeriesRow row;
    row.t_s = t;
    for (Eigen::Vector3d* v : {&row.acc_bias_sigma, &row.gyro_bias_est, &row.gyro_bias_true,
                               &row.gyro_bias_sigma, &row.att_err_deg, &row.att_sigma_deg}) {
      v->setZero();
    }
    row.acc_bias_true = Eigen::Vector3d::Zero();
    row.acc_bias_est = Eigen::Vector3d(t < t_conv ? early : late, 0.0, 0.0);
    run.coop_series.push_back(row);
  }
  c.mc.runs.push_back(run);
  return c;
}

TEST(PaperJudgement, SteadyDeputyIsJudgedOnConvergenceTime) {
  const std::string claim = "A steady deputy converges only after about 200 s";
  std::map<std::string, CaseResult> r;
  r["case3_steady_deputy"] = steady(200.0, 30e-3, 10e-3);
  r["case3_steady_deputy_same_altitude"] = steady(100.0, 20e-3, 8e-3);
  const Verdict ok = find(judge_conclusions(r), claim);
  EXPECT_TRUE(ok.reproduced) << ok.evidence;
  EXPECT_NE(ok.evidence.find("convergence time (horizontal b_a within 1.5x its final level) 200 s"),
            std::string::npos)
      << ok.evidence;
  r["case3_steady_deputy"] = steady(40.0, 30e-3, 10e-3);  // converges early: not the paper's Fig. 18
  EXPECT_FALSE(find(judge_conclusions(r), claim).reproduced);
  r["case3_steady_deputy"] = steady(200.0, 30e-3, 10e-3);
  r["case3_steady_deputy_same_altitude"] = steady(200.0, 40e-3, 12e-3);  // same altitude worse
  EXPECT_FALSE(find(judge_conclusions(r), claim).reproduced);
}

// A two-deputy case whose b_a(2) error falls linearly from `start` at t = 0 to `end` at 300 s
// (cooperative) and stays at 25e-3 without cooperation.
CaseResult settling(double start, double end) {
  CaseResult c = with_coop({4e-3, (start + end) / 2.0, 0.4e-3}, {0.03, 0.04, 0.05});
  c.scenario.duration_s = 300.0;
  c.scenario.rms_from_s = 60.0;
  RunResult run;
  for (double t = 0.1; t <= 300.0; t += 0.1) {
    SeriesRow row;
    row.t_s = t;
    for (Eigen::Vector3d* v :
         {&row.acc_bias_sigma, &row.acc_bias_true, &row.gyro_bias_est, &row.gyro_bias_true,
          &row.gyro_bias_sigma, &row.att_err_deg, &row.att_sigma_deg}) {
      v->setZero();
    }
    row.acc_bias_est = Eigen::Vector3d(4e-3, start + (end - start) * t / 300.0, 0.4e-3);
    run.coop_series.push_back(row);
    row.acc_bias_est = Eigen::Vector3d(25e-3, 25e-3, 0.4e-3);
    run.nocoop_series.push_back(row);
  }
  c.mc.runs.push_back(run);
  return c;
}

TEST(PaperJudgement, TwoDeputyConvergenceIsJudgedOnTheSettledError) {
  const std::string claim = "Two deputies make all biases converge";
  std::map<std::string, CaseResult> r;
  // Mean from 60 s about 18e-3 (above 0.3 x 49e-3), settled level about 11e-3: converged.
  for (const std::string& name : table2_case_names()) r[name] = settling(28e-3, 10e-3);
  const Verdict ok = find(judge_conclusions(r), claim);
  EXPECT_TRUE(ok.reproduced) << ok.evidence;
  // An error that stays at 20e-3 has not converged, whatever it beats.
  r["mu0_dchi20_r40"] = settling(20e-3, 20e-3);
  EXPECT_FALSE(find(judge_conclusions(r), claim).reproduced);
  // An error that grows back above the threshold at the end has not converged either.
  r["mu0_dchi20_r40"] = settling(5e-3, 20e-3);
  EXPECT_FALSE(find(judge_conclusions(r), claim).reproduced);
}

}  // namespace
}  // namespace coopnav::sim
