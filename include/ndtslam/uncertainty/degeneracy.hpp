#pragma once
#include <Eigen/Core>

#include "ndtslam/core/point_cloud.hpp"
#include "ndtslam/core/se3.hpp"

namespace ndtslam::uncertainty {

// How well a scan's geometry constrains each direction of a match: a long featureless
// tunnel leaves the direction along it weak, an open flat field leaves x, y and yaw weak.
// From a 6x6 Hessian ([t, rotvec]); per block (translation, rotation), ratio = smallest /
// largest eigenvalue; a block is degenerate below its bound.
// Bounds on smallest / largest eigenvalue per block of planeHessian. Chosen from
// measurements: translation 0.049-0.077 at the lowest on KITTI 00 frames 0-30 and 60 s of the
// simulated exp4 and exp6, ~1e-5 in a tunnel; rotation 0.0074 at the lowest in the simulated
// dense city (the ground's lever arms dwarf yaw), ~0 on an open field.
struct DegeneracyBounds {
    double t = 0.02, r = 0.002;
};

struct Degeneracy {
    double ratio_t = 1.0, ratio_r = 1.0;
    bool degenerate = false;
    Eigen::Vector3d weakest_t = Eigen::Vector3d::UnitX();  // eigenvector of the smallest eigenvalue (target frame)
};
Degeneracy degeneracy(const Matrix6d& hessian, const DegeneracyBounds& bounds);

// The Gauss-Newton Hessian of a point-to-plane cost on the scan's own planes (sensor frame):
// per voxel of edge `voxel` with >= 10 points whose covariance is planar (smallest eigenvalue
// < 0.1 x the middle one, middle > 0.05 x the largest: not a single laser line), normal n at centroid c adds [n; c x n][n; c x n]'. Why not the NDT
// Hessian: NDT's cells cut a plane into pieces whose Gaussians constrain motion along the
// plane too, so in a perfect tunnel the NDT Hessian still has 6 % of its largest eigenvalue
// along the tunnel (measured) and the match sticks at the prediction; the plane normals
// show the tunnel for what it is. Meant for the raw scan (a downsampled one has too few
// points a voxel to tell a plane from a corner).
// `stride`: every stride-th point only (a raw scan has points to spare; 3 keeps the cost near
// 0.7 ms for 70,000 points with the same flags on the drives measured).
Matrix6d planeHessian(const PointCloud& cloud, double voxel = 2.0, int stride = 3);

// The information of an edge (order [t, r], edge frame) with every direction the Hessian
// leaves weak made as weak: along an eigenvector v of a block with eigenvalue l < bound *
// l_max the information is scaled by s = max(l / (bound l_max), 1e-6), i.e. the covariance
// along v grows by 1/s. Omega' = D Omega D with D = blockdiag(U_t S_t^1/2 U_t', U_r S_r^1/2 U_r'),
// so it stays positive definite; directions above the bound are unchanged.
// R_target_edge rotates edge-frame vectors into the Hessian's target frame.
Matrix6d inflateDegenerate(const Matrix6d& information, const Matrix6d& hessian,
                           const Eigen::Matrix3d& R_target_edge, const DegeneracyBounds& bounds);

// Solution remapping (Zhang, Kaess, Singh 2016): along the directions the plane Hessian
// (sensor frame) leaves weak, the match cannot tell where it is, so the pose keeps the
// prediction's component there (weight 1 - s, s as in inflateDegenerate) and the match's
// elsewhere. Poses are T_world_sensor of the match and of the prediction.
Eigen::Isometry3d remapDegenerate(const Eigen::Isometry3d& matched, const Eigen::Isometry3d& predicted,
                                  const Matrix6d& hessian, const DegeneracyBounds& bounds);

// An edge's information from a 6x6 Hessian H over the pose perturbation [t, rotvec] in H's
// (target) frame: scale x H seen in the edge frame (R_target_edge rotates edge-frame vectors
// into H's frame), symmetric, eigenvalues floored at max(1e-9, 1e-6 x the largest) so that it
// stays positive definite along directions H leaves unconstrained.
Matrix6d hessianInformation(const Matrix6d& H, double scale, const Eigen::Matrix3d& R_target_edge);

// An edge's information at the paper's level in the shape of the scan's own planes
// (graph edge_model "geometry"): the plane Hessian H (sensor frame) divided by its mean
// translation eigenvalue, so that an isotropic scene gives eq 9's 1 / (C_p^2 U) in
// translation, rotation gets the planes' lever arms, and a direction no plane constrains
// gets (almost) no information (hessianInformation's floor). Zero when H has no translation
// information.
Matrix6d geometryInformation(const Matrix6d& H, double U, double C_p, const Eigen::Matrix3d& R_target_edge);

}  // namespace ndtslam::uncertainty
