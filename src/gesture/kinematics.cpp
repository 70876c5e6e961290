#include "onlinesurg/gesture/kinematics.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <numbers>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/csv.hpp"
#include "onlinesurg/io/file.hpp"

namespace onlinesurg::gesture {
namespace {

std::vector<int> used_arms(const KinematicFeatureOptions& o) {
  std::vector<int> arms;
  if (o.master) arms.insert(arms.end(), {kMasterLeft, kMasterRight});
  if (o.slave) arms.insert(arms.end(), {kSlaveLeft, kSlaveRight});
  return arms;
}

int per_arm(const KinematicFeatureOptions& o) {
  return 3 * (int{o.positions} + int{o.rotations} + int{o.linear_velocities} +
              int{o.angular_velocities}) +
         int{o.gripper};
}

/// Nearest rotation to a 3×3 matrix (SVD projection onto SO(3)).
Eigen::Matrix3d project_to_rotation(const Eigen::Matrix3d& m) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

/// Block means of the raw features of one trial: ⌈T/d⌉ × D.
Eigen::MatrixXd block_features(const KinematicNormalizer& n, const Eigen::MatrixXd& columns) {
  const int d = n.options().decimation;
  const Eigen::Index t_len = columns.rows();
  const Eigen::Index blocks = (t_len + d - 1) / d;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(blocks, n.options().dimension());
  Eigen::RowVectorXd frame(n.options().dimension());
  for (Eigen::Index t = 0; t < t_len; ++t) {
    n.frame_features(columns.row(t), frame);
    out.row(t / d) += frame;
  }
  for (Eigen::Index b = 0; b < blocks; ++b) {
    const Eigen::Index count = std::min<Eigen::Index>(d, t_len - b * d);
    out.row(b) /= static_cast<double>(count);
  }
  return out;
}

}  // namespace

Eigen::MatrixXd parse_jigsaws_columns(std::string_view text, const std::string& source) {
  const io::CsvTable table =
      io::parse_csv(text, source, {.expected_columns = kJigsawsColumns, .allow_header = false});
  if (table.rows.empty()) throw InputError(source, "no kinematics lines");
  Eigen::MatrixXd out(static_cast<Eigen::Index>(table.rows.size()), kJigsawsColumns);
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    for (int c = 0; c < kJigsawsColumns; ++c) {
      out(static_cast<Eigen::Index>(r), c) = table.rows[r][static_cast<std::size_t>(c)];
    }
  }
  return out;
}

Eigen::MatrixXd read_jigsaws_columns(const std::filesystem::path& path) {
  return parse_jigsaws_columns(io::read_file(path), path.string());
}

Trajectory jigsaws_trajectory(const Eigen::MatrixXd& columns, const JigsawsOptions& options) {
  check_options(options, "JigsawsOptions");
  check_argument(columns.cols() == kJigsawsColumns, "jigsaws_trajectory: need 76 columns, got ",
                 columns.cols());
  Trajectory t;
  t.samples.reserve(static_cast<std::size_t>(columns.rows()));
  for (Eigen::Index n = 0; n < columns.rows(); ++n) {
    TrajectorySample s;
    s.time_s = static_cast<double>(n) / options.rate_hz;
    for (int i = 0; i < 2; ++i) {
      const int b = (kSlaveLeft + i) * kJigsawsArmColumns;
      InstrumentState& st = s.instrument[static_cast<std::size_t>(i)];
      st.position_mm = options.position_scale * columns.row(n).segment<3>(b).transpose();
      st.gripper = columns(n, b + 18) < options.gripper_closed_below ? 1.0 : 0.0;
    }
    t.samples.push_back(s);
  }
  return t;
}

bool KinematicFeatureOptions::is_valid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!slave && !master) return fail("slave or master must be set");
  if (per_arm(*this) == 0) return fail("at least one feature group must be set");
  if (decimation < 1 || decimation > 60) return fail("decimation in [1, 60]");
  if (!(min_deviation > 0)) return fail("min_deviation > 0");
  return true;
}

int KinematicFeatureOptions::dimension() const {
  return per_arm(*this) * static_cast<int>(used_arms(*this).size());
}

Eigen::Matrix3d jigsaws_rotation(const RowRef& line, int arm) {
  const int b = arm * kJigsawsArmColumns + 3;
  Eigen::Matrix3d r;
  r << line[b], line[b + 1], line[b + 2], line[b + 3], line[b + 4], line[b + 5], line[b + 6],
      line[b + 7], line[b + 8];
  return r;
}

void KinematicNormalizer::frame_features(const RowRef& line, MutableRowRef out) const {
  Eigen::Index k = 0;
  for (int arm = 0; arm < 4; ++arm) {  // the order of used_arms, without allocating
    if (arm < kSlaveLeft ? !options_.master : !options_.slave) continue;
    const int b = arm * kJigsawsArmColumns;
    const Eigen::Matrix3d r = jigsaws_rotation(line, arm);
    if (options_.positions) {
      out.segment<3>(k) = line.segment<3>(b);
      k += 3;
    }
    if (options_.rotations) {
      Eigen::Quaterniond q(reference_[static_cast<std::size_t>(arm)].transpose() * r);
      q.normalize();
      const Eigen::AngleAxisd aa(q);
      const double angle =
          aa.angle() > std::numbers::pi ? aa.angle() - 2 * std::numbers::pi : aa.angle();
      out.segment<3>(k) = (angle * aa.axis()).transpose();
      k += 3;
    }
    if (options_.linear_velocities) {
      out.segment<3>(k) = line.segment<3>(b + 12);
      k += 3;
    }
    if (options_.angular_velocities) {
      out.segment<3>(k) = (r.transpose() * line.segment<3>(b + 15).transpose()).transpose();
      k += 3;
    }
    if (options_.gripper) out[k++] = line[b + 18];
  }
}

KinematicNormalizer KinematicNormalizer::fit(const std::vector<const Eigen::MatrixXd*>& trials,
                                             const KinematicFeatureOptions& options) {
  check_options(options, "KinematicFeatureOptions");
  KinematicNormalizer n;
  n.options_ = options;
  std::array<Eigen::Matrix3d, 4> sum{};
  for (auto& s : sum) s.setZero();
  Eigen::Index frames = 0;
  for (const Eigen::MatrixXd* t : trials) {
    check_argument(t != nullptr && t->cols() == kJigsawsColumns,
                   "KinematicNormalizer::fit: every trial needs 76 columns");
    check_argument(t->allFinite(), "KinematicNormalizer::fit: a trial holds a non-finite value");
    for (Eigen::Index r = 0; r < t->rows(); ++r) {
      for (int arm = 0; arm < 4; ++arm)
        sum[static_cast<std::size_t>(arm)] += jigsaws_rotation(t->row(r), arm);
    }
    frames += t->rows();
  }
  check_argument(frames > 0, "KinematicNormalizer::fit: no frames");
  for (int arm = 0; arm < 4; ++arm) {
    n.reference_[static_cast<std::size_t>(arm)] =
        project_to_rotation(sum[static_cast<std::size_t>(arm)]);
  }
  const int dims = options.dimension();
  Eigen::RowVectorXd s1 = Eigen::RowVectorXd::Zero(dims);
  Eigen::RowVectorXd s2 = Eigen::RowVectorXd::Zero(dims);
  double count = 0;
  for (const Eigen::MatrixXd* t : trials) {
    const Eigen::MatrixXd f = block_features(n, *t);
    s1 += f.colwise().sum();
    s2 += f.array().square().colwise().sum().matrix();
    count += static_cast<double>(f.rows());
  }
  n.mean_ = s1 / count;
  n.deviation_ = (s2 / count - n.mean_.array().square().matrix()).cwiseMax(0).cwiseSqrt();
  n.inverse_deviation_ = n.deviation_.unaryExpr(
      [&options](double s) { return s > options.min_deviation ? 1.0 / s : 0.0; });
  return n;
}

KinematicNormalizer KinematicNormalizer::fit(const Eigen::MatrixXd& trial,
                                             const KinematicFeatureOptions& options) {
  return fit(std::vector<const Eigen::MatrixXd*>{&trial}, options);
}

void KinematicNormalizer::standardize(MutableRowRef features) const {
  features = ((features - mean_).array() * inverse_deviation_.array()).matrix();
}

Eigen::MatrixXd KinematicNormalizer::apply(const Eigen::MatrixXd& columns) const {
  check_argument(columns.cols() == kJigsawsColumns && mean_.size() == options_.dimension(),
                 "KinematicNormalizer::apply: need a fitted normaliser and 76 columns");
  Eigen::MatrixXd f = block_features(*this, columns);
  for (Eigen::Index r = 0; r < f.rows(); ++r) standardize(f.row(r));
  return f;
}

}  // namespace onlinesurg::gesture
