#pragma once
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <vector>

#include "ndtslam/core/se3.hpp"

namespace ndtslam::graph {

// A relative-pose constraint (seed paper eq 11-12): measured T_i_j with information in the
// order [translation, rotation] (the paper's Omega of eq 8-10, or a Hessian covariance).
struct Edge {
    int i = 0, j = 0;
    Eigen::Isometry3d T_i_j = Eigen::Isometry3d::Identity();
    Matrix6d information = Matrix6d::Identity();
    bool robust = false;  // loop closures: Huber loss bounds the pull of a false loop
};

// An absolute position measurement (GNSS): the world position of the point `lever` (in the
// node's frame) is `position`, with `information` (inverse covariance, world frame).
struct PositionPrior {
    int node = 0;
    Eigen::Vector3d lever = Eigen::Vector3d::Zero();
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
    bool robust = true;  // Huber: GNSS multipath in street canyons gives outliers of metres
};

// The world's up axis seen from a node is `up_in_node` within sigma_rad: holds roll and pitch
// (not yaw) when position priors alone leave a rotation free (a straight drive).
struct UpPrior {
    int node = 0;
    Eigen::Vector3d up_in_node = Eigen::Vector3d::UnitZ();
    double sigma_rad = 0.1;
};

struct OptimizeResult {
    bool converged = false;
    int iterations = 0;
    double initial_cost = 0.0, final_cost = 0.0;
    int rejected = 0;  // robust edges dropped by the consistency check
};

// Pose graph on Ceres: quaternion manifold, residual = sqrt(information) x SE(3) error, the
// first pose held constant for the gauge, sparse Cholesky.
class PoseGraph {
public:
    PoseGraph();
    ~PoseGraph();
    int addNode(double t, const Eigen::Isometry3d& initial);
    void addEdge(const Edge& e);  // throws Error on unknown nodes or a non-PD information
    // With position priors the gauge is theirs: no pose is held constant any more.
    void addPositionPrior(const PositionPrior& p);  // throws Error like addEdge
    void addUpPrior(const UpPrior& p);
    // Moves every node by T (world' = T world), e.g. onto the frame of position priors.
    void transformAll(const Eigen::Isometry3d& T);
    std::size_t numNodes() const { return poses_.size(); }
    const std::vector<Edge>& edges() const { return edges_; }
    OptimizeResult optimize(int max_iterations = 50);
    Eigen::Isometry3d pose(int i) const;
    double time(int i) const { return times_[std::size_t(i)]; }
    // Marginal covariance of every node ([t, r] in the node frame); empty when Ceres cannot
    // compute it (rank-deficient graph).
    // SelectedInversion: Takahashi's recursion on the sparse LDL' factor (see pose_graph.cpp);
    // Ceres: ceres::Covariance (SPARSE_QR), the reference in the tests, whose cost grows with
    // the square of the graph (one back-substitution per pose).
    enum class CovarianceMethod { SelectedInversion, Ceres };
    std::vector<Matrix6d> marginalCovariances(CovarianceMethod method = CovarianceMethod::SelectedInversion) const;

    double loop_loss_scale = 1.0;  // Huber scale of robust edges and priors (in whitened units)
    // Consistency check: after a solve, the robust edge with the largest chi2 above this bound
    // is dropped and the graph solved again (chi2 with 6 dof, 99.9 %: 22.46).
    double loop_chi2_max = 22.46;
    bool edgeActive(std::size_t k) const { return active_[k]; }

private:
    struct Pose {
        Eigen::Vector3d p;
        Eigen::Quaterniond q;
    };
    std::vector<Pose> poses_;
    std::vector<double> times_;
    std::vector<Edge> edges_;
    std::vector<bool> active_;
    std::vector<PositionPrior> priors_;
    std::vector<UpPrior> up_priors_;
    double chi2(const Edge& e) const;
};

// 95 % radius of a 3D position covariance: sqrt(chi2_3(0.95) * largest eigenvalue).
double radius95(const Eigen::Matrix3d& position_covariance);

}  // namespace ndtslam::graph
