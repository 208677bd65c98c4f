// Stress and couple stress from contact forces and moments (Bardet & Proubet; spec section 4).
//
//   sigma_ab = (1/V) sum_c l_a f_b      l: branch vector from i to j, f: force on j (by i)
//   m_a      = (1/V) sum_c l_a m        m: moment exerted by i on j (= -M of the contact law)
// Index a is the plane-normal (branch) direction, b the force component; the tensor is not
// symmetrised. Compression is positive. With axes x lateral, y vertical, sigma(1,1) = sigma_yy is
// the paper's sigma_11 and sigma(0,0) = sigma_xx its sigma_22.
//
// For a set of discs the same sums are taken disc by disc, S_p = -sum_{c of p} (x_c - x_p) (x) f_c,
// which splits every contact between its two discs and counts wall and membrane contacts too.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "mdem/boundaries.hpp"
#include "mdem/contacts.hpp"
#include "mdem/particles.hpp"

namespace mdem {

struct DiscStress {
  Eigen::Matrix2d sigma_v = Eigen::Matrix2d::Zero();  // N m: sum of (x_c - x_p)(x)f, sign flipped
  Eigen::Vector2d couple_v = Eigen::Vector2d::Zero(); // N m^2: the same for the contact moments
};

/// Per-disc sums S_p (stress times volume) from the last force pass. Call between the force pass
/// and the integration, so that the positions are those the forces were computed at.
std::vector<DiscStress> disc_stress_sums(const Particles& p, const ContactList& cl,
                                         const WallContacts& wc);

struct StressResult {
  Eigen::Matrix2d sigma = Eigen::Matrix2d::Zero();   // Pa, sigma(a, b), a = plane normal
  Eigen::Vector2d couple = Eigen::Vector2d::Zero();  // N m / m^2 = N/m per unit thickness
};

/// Stress over the discs with mask[k] != 0, divided by volume (m^3 = area x 1 m). The discs are
/// summed in the order `order` lists their array indices (pass Particles::index_of: id order, the
/// same bits whatever the arrays' order), or in array order if `order` is empty.
StressResult set_stress(const std::vector<DiscStress>& sums, const std::vector<std::uint8_t>& mask,
                        double volume, std::span<const std::uint32_t> order = {});

/// Pair form over contacts [begin, end) (both discs in the set): (1/V) sum l (x) f.
StressResult pair_stress(const Particles& p, const ContactList& cl, std::size_t begin,
                         std::size_t end, double volume);

}  // namespace mdem
