#include "mobman/identification/motion_log.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "mobman/model/robot_description.h"
#include "support/test_support.h"

namespace mobman {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const std::vector<std::string> kJoints = {"waist", "shoulder"};

std::string ReadError(const std::string& csv, int min_rows = 2) {
  testing::TempDir dir;
  testing::WriteText(dir.file("log.csv"), csv);
  try {
    ReadMotionLog(dir.file("log.csv"), kJoints, LogOptions(), min_rows);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(MotionLog, ReadsEveryColumnInJointOrder) {
  testing::TempDir dir;
  // Columns in any order; joints in the robot's order in the result.
  testing::WriteText(dir.file("log.csv"),
                     "t,q_shoulder,q_waist,dq_waist,dq_shoulder,ddq_waist,ddq_shoulder,"
                     "tau_shoulder,tau_waist\n"
                     "0.0, 0.2, 0.1, 1, 2, 3, 4, 5, 6\n"
                     "0.001,0.3,0.4,1.5,2.5,3.5,4.5,5.5,6.5\r\n");
  const MotionLog log = ReadMotionLog(dir.file("log.csv"), kJoints);
  ASSERT_EQ(log.rows(), 2);
  EXPECT_EQ(log.effort, EffortKind::kTorque);
  EXPECT_FALSE(log.dq_derived || log.ddq_derived);
  EXPECT_EQ(log.q(0, 0), 0.1);  // waist
  EXPECT_EQ(log.q(0, 1), 0.2);  // shoulder
  EXPECT_EQ(log.dq(1, 1), 2.5);
  EXPECT_EQ(log.tau(1, 0), 6.5);
  EXPECT_EQ(log.t[1], 0.001);
  EXPECT_EQ(log.voltage.size(), 0);
}

TEST(MotionLog, ReadsCurrentsAndVoltages) {
  testing::TempDir dir;
  testing::WriteText(dir.file("log.csv"),
                     "t,q_waist,q_shoulder,dq_waist,dq_shoulder,ddq_waist,ddq_shoulder,"
                     "i_waist,i_shoulder,u_shoulder,u_waist\n"
                     "0,0,0,0,0,0,0,1,2,3,4\n"
                     "0.001,0,0,0,0,0,0,1.5,2.5,3.5,4.5\n");
  const MotionLog log = ReadMotionLog(dir.file("log.csv"), kJoints);
  EXPECT_EQ(log.effort, EffortKind::kCurrent);
  EXPECT_EQ(log.current(1, 1), 2.5);
  ASSERT_EQ(log.voltage.cols(), 2);
  EXPECT_EQ(log.voltage(0, 0), 4);  // waist
  EXPECT_EQ(log.voltage(1, 1), 3.5);
}

TEST(MotionLog, DerivesSpeedsAndAccelerationsFromIrregularSamples) {
  // q = A sin(w t) at 1 kHz with +-30 % jitter in the sampling times.
  const double A = 0.5, w = 2 * M_PI * 1.0;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> jitter(-0.3e-3, 0.3e-3);
  std::ostringstream csv;
  csv << "t,q_waist,q_shoulder,i_waist,i_shoulder\n";
  csv.precision(17);
  std::vector<double> ts;
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * 1e-3 + (k > 0 && k < 3000 ? jitter(rng) : 0.0);
    ts.push_back(t);
    csv << t << "," << A * std::sin(w * t) << "," << -A * std::sin(w * t) << ",0,0\n";
  }
  testing::TempDir dir;
  testing::WriteText(dir.file("log.csv"), csv.str());
  const MotionLog log = ReadMotionLog(dir.file("log.csv"), kJoints);
  EXPECT_TRUE(log.dq_derived && log.ddq_derived);
  EXPECT_EQ(log.effort, EffortKind::kCurrent);
  // Away from the ends (0.2 s, four periods of the 20 Hz cut-off), the
  // errors are the resampling's O(h^2) and the filter's attenuation at
  // 1 Hz (1 - 1e-10): 1e-3 of the amplitude of each derivative.
  for (int r = 200; r < log.rows() - 200; ++r) {
    const double t = ts[r];
    EXPECT_NEAR(log.dq(r, 0), A * w * std::cos(w * t), 1e-3 * A * w) << "t = " << t;
    EXPECT_NEAR(log.ddq(r, 0), -A * w * w * std::sin(w * t), 1e-3 * A * w * w) << "t = " << t;
    EXPECT_NEAR(log.dq(r, 1), -log.dq(r, 0), 1e-12);
  }
}

TEST(MotionLog, FilterRemovesNoiseAboveTheCutoff) {
  // A 100 Hz component (5 times the cut-off) is attenuated by the squared
  // 4th-order Butterworth, 1 / (1 + 5^8) ~ 2.6e-6, before differentiation.
  const int n = 2001;
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, 2.0);
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) x[i] = 1e-3 * std::sin(2 * M_PI * 100.0 * t[i]);
  const Eigen::VectorXd d = FilteredDerivative(t, x, LogOptions());
  // Unfiltered the derivative's amplitude would be 1e-3 * 628 = 0.63.
  EXPECT_LT(d.segment(200, n - 400).cwiseAbs().maxCoeff(), 0.63 * 1e-4);
}

TEST(MotionLog, BadInputNamesTheFileTheLineOrTheColumn) {
  const std::string ok = "t,q_waist,q_shoulder,tau_waist,tau_shoulder\n";
  EXPECT_THAT(ReadError("t,q_waist,tau_waist,tau_shoulder\n0,0,0,0\n"),
              AllOf(HasSubstr("log.csv"), HasSubstr("missing column 'q_shoulder'")));
  EXPECT_THAT(ReadError("t,q_waist,q_shoulder,q_elbow,tau_waist,tau_shoulder\n"),
              AllOf(HasSubstr("column 4 'q_elbow'"), HasSubstr("joint 'elbow' is not in the robot"),
                    HasSubstr("waist, shoulder")));
  EXPECT_THAT(ReadError("t,q_waist,q_waist,q_shoulder\n"), HasSubstr("duplicate column"));
  EXPECT_THAT(ReadError("t,q_waist,q_shoulder,speed\n"), HasSubstr("unknown column"));
  EXPECT_THAT(ReadError("t,q_waist,q_shoulder\n0,0,0\n"), HasSubstr("needs tau_<joint>"));
  EXPECT_THAT(ReadError("t,q_waist,q_shoulder,dq_waist,tau_waist,tau_shoulder\n"),
              HasSubstr("'dq_waist' is given but not for every joint"));
  EXPECT_THAT(ReadError("t,q_waist,q_shoulder,i_waist,i_shoulder,u_waist\n"),
              HasSubstr("'u_waist' is given but not for every joint"));
  EXPECT_THAT(ReadError("t,q_waist,q_shoulder,tau_waist,tau_shoulder,i_waist,i_shoulder\n"),
              HasSubstr("has both tau_<joint> and i_<joint>"));
  EXPECT_THAT(ReadError(ok + "0,0,0,0,0\n0.1,0,0,0,0\n0.1,0,0,0,0\n"),
              AllOf(HasSubstr("line 4"), HasSubstr("t = 0.1 is not after the previous t = 0.1")));
  EXPECT_THAT(ReadError(ok + "0,0,nan,0,0\n"),
              AllOf(HasSubstr("line 2, column 'q_shoulder'"), HasSubstr("not finite")));
  EXPECT_THAT(ReadError(ok + "0,0,abc,0,0\n"), HasSubstr("'abc' is not a number"));
  EXPECT_THAT(ReadError(ok + "0,0,0,0\n"), HasSubstr("line 2: 4 fields, the header has 5"));
  EXPECT_THAT(ReadError(ok + "0,0,0,0,0\n0.1,0,0,0,0\n"),
              HasSubstr("2 samples, at least 5 are needed"));  // speeds must be derived
  EXPECT_THAT(ReadError(""), HasSubstr("is empty"));
  testing::TempDir dir;
  try {
    ReadMotionLog(dir.file("missing.csv"), kJoints);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot be opened"));
  }
}

TEST(MotionLog, CutoffAboveHalfTheSamplingRateIsRefused) {
  std::ostringstream csv;
  csv << "t,q_waist,q_shoulder,tau_waist,tau_shoulder\n";
  for (int k = 0; k < 20; ++k) csv << k * 0.01 << ",0,0,0,0\n";  // 100 Hz
  testing::TempDir dir;
  testing::WriteText(dir.file("log.csv"), csv.str());
  LogOptions o;
  o.derivative_cutoff_hz = 60.0;
  try {
    ReadMotionLog(dir.file("log.csv"), kJoints, o);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("60 Hz is not below half the sampling rate (50 Hz)"));
  }
  o.filter_order = 3;
  EXPECT_THROW(o.Validate(), InputError);
}

}  // namespace
}  // namespace mobman
