#pragma once
// Measurement regions (PFC's measurement spheres): porosity from exact sphere-sphere
// intersection volumes rather than centroid counts, coordination number and the average stress
// tensor of the particles whose centres lie inside (thesis Eq. 4.15-4.24).

#include <array>
#include <cstddef>
#include <functional>
#include <vector>

#include "dem/core/vec3.h"

namespace sandbridge::dem {

class Simulation;

/// Volume common to two spheres of radii r1, r2 whose centres are d apart (exact lens volume).
double sphere_intersection_volume(double r1, double r2, double d);

struct MeasurementSphere {
  Vec3 centre;
  double radius = 0.0;  ///< m
};

struct Measurement {
  double porosity = 0.0;        ///< 1 - (solid volume inside the sphere) / (sphere volume)
  std::size_t n_particles = 0;  ///< particles with their centre inside
  double coordination = 0.0;    ///< mean contacts per particle of those
  /// Average stress (Pa), compression positive, symmetric part, row-major xx xy xz yx ...:
  /// sigma = -(1 - n) / sum V_p * sum_p sum_c (x_c - x_p) (x) F_c (Eq. 4.24, PFC's form with the
  /// porosity correction).
  std::array<double, 9> stress{};
  /// Strain rate (1/s), row-major, tension positive: the symmetric part of the best-fit velocity
  /// gradient of the particles inside (velocity_gradient_fit); zero when it is not defined.
  std::array<double, 9> strain_rate{};
  double mean_stress() const { return (stress[0] + stress[4] + stress[8]) / 3.0; }
};

/// Least-squares fit of values v_p = a + G (x_p - x_mean) over points x_p: the best-fit
/// gradient G (row-major, G[3 i + j] = d v_i / d x_j). With velocities it is the velocity
/// gradient; with displacements the displacement gradient.
struct GradientFit {
  bool defined = false;  ///< false with fewer than four points not in one plane
  std::array<double, 9> gradient{};
  std::array<double, 9> symmetric() const;  ///< (G + G^T) / 2: strain rate (strain)
  std::array<double, 9> skew() const;       ///< (G - G^T) / 2: spin (rotation)
};
GradientFit fit_gradient(const std::vector<Vec3>& points, const std::vector<Vec3>& values);

/// Measures a region of the current state (periodic images through the domain).
Measurement measure(const Simulation& sim, const MeasurementSphere& region);

/// Visits every force a particle receives from a contact in overlap, a wall contact or an
/// intact parallel bond (its force, not its moment), with the branch vector from the particle's
/// centre to the contact point (minimum image): f(particle, arm, force_on_particle, is_bond).
/// The terms of the average stress of Eq. 4.24.
void for_each_contact_force(
    const Simulation& sim,
    const std::function<void(std::size_t, const Vec3&, const Vec3&, bool)>& f);

/// The part common to every region shape: given which particles are inside (their centre), the
/// region's porosity and its particles' solid volume, fills the coordination number, the
/// average stress (Eq. 4.24) and the strain rate of `m`.
void measure_inside(const Simulation& sim, const std::vector<char>& inside,
                    double particle_volume_inside, Measurement& m);

}  // namespace sandbridge::dem
