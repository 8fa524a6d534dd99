// Dense rigid alignment of depth frames and point clouds: the ICP family
// with each choice of Rusinkiewicz & Levoy's taxonomy ("Efficient variants of
// the ICP algorithm", 3DIM 2001) a config value (icp_options.h).
//
// One iteration: select source samples (once per pyramid level,
// sampling.h), transform them by the current target_from_source, associate
// each with a target point, reject incompatible pairs (association.h), and
// minimise the metric over the pose (internal/icp_objective.h, one class per
// metric):
//
//   point_to_point      sum |T p - q|^2, closed form (Horn/Kabsch through
//                       AlignPoints, libbundle/geometry/alignment.h);
//   point_to_plane      sum (n_q . (T p - q))^2 linearised with small angles
//                       (Chen & Medioni 1992; KinectFusion, Newcombe 2011):
//                       one 6x6 Gauss-Newton step per association;
//   point_to_plane_lm   the same energy minimised on SE(3) by Levenberg-
//                       Marquardt (exact exp update, several damped steps per
//                       association);
//   symmetric           sum ((T p - q) . (n_p + n_q))^2 in Rusinkiewicz's
//                       rotate-halfway linearisation ("A symmetric objective
//                       function for ICP", TOG 2019, eq. 9-10).
//
// With color_weight > 0 (point_to_plane and symmetric, projective
// association, both frames with intensity) every pair adds the photometric
// residual color_weight * (I_target(pi(T p)) - I_source(p)), linearised with
// the target's image gradient (dense RGB-D odometry in the style of Kerl et
// al. 2013 / Park et al. 2017); it constrains the motions that geometry leaves
// free (a textured wall).
//
// Increments are applied on the left: T <- Exp(omega, t) * T, with T =
// target_from_source. Pyramid levels run coarsest first; level 0 is the
// input resolution.
//
// The layer depends on frames, geometry and util only, so the bundler and the
// KinectFusion tracker (libbundle/tracking) share it without either pulling
// in the other.
#ifndef LIBBUNDLE_REGISTRATION_ICP_H_
#define LIBBUNDLE_REGISTRATION_ICP_H_

#include "libbundle/geometry/pose.h"
#include "libbundle/registration/icp_frame.h"
#include "libbundle/registration/icp_options.h"
#include "libbundle/registration/icp_summary.h"
#include "libbundle/util/status.h"

namespace bundle {

// Aligns `source` to `target` starting from *target_from_source, which is
// overwritten with the result (left unchanged when the alignment fails).
// InvalidArgument for invalid options, frames with different numbers of
// levels than options.num_levels, or a colour term without intensity.
StatusOr<IcpSummary> AlignFrames(const IcpFrame& source, const IcpFrame& target,
                                 const IcpOptions& options,
                                 Pose3d* target_from_source);

// The same for unstructured clouds: one level (iterations_per_level[0]),
// nearest-neighbour association whatever options.association says, no
// colour term. InvalidArgument for empty clouds or normals of the wrong size.
StatusOr<IcpSummary> AlignPointClouds(const IcpPointCloud& source,
                                      const IcpPointCloud& target,
                                      const IcpOptions& options,
                                      Pose3d* target_from_source);

}  // namespace bundle

#endif  // LIBBUNDLE_REGISTRATION_ICP_H_
