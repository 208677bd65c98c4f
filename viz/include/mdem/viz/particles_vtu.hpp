// The standard particle and contact fields of mdem's VTU snapshots, built from the kernels' data.
// Analysis fields (rotation increment, local volumetric strain, band index, stresses) are added by
// the caller as extra FieldSets; nothing here needs to change for them.
//
// Conventions, stated in every field doc: SI units (forces per metre of thickness); x lateral
// (the paper's x2), y vertical (the paper's x1, the loading direction); angles, angular velocities
// and moments counter-clockwise positive; compressive normal force positive.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "mdem/contacts.hpp"
#include "mdem/particles.hpp"
#include "mdem/viz/fields.hpp"
#include "mdem/viz/vtu.hpp"

namespace mdem::viz {

/// Point data of every disc, in array order: id, radius, velocity, angular_velocity, rotation,
/// tracer, membrane, group.
FieldSet particle_fields(const Particles& p);

/// The contacts drawn: the touching ones of the last force pass, in list order.
struct ContactLines {
  std::vector<std::uint32_t> a, b;        // particle array indices (a has the lower id)
  std::vector<std::uint32_t> contact;     // index into the ContactList
  [[nodiscard]] std::size_t size() const { return contact.size(); }
};
ContactLines touching_contacts(const ContactList& cl);

/// Cell data of the touching contacts (in the order of `lines`): normal_force, shear_force,
/// rolling_moment, force, sliding, rolling_slip, boundary, branch_length.
FieldSet contact_fields(const Particles& p, const ContactList& cl, const ContactLines& lines);

/// particles.vtu: one vertex per disc with particle_fields(p) plus `extra` point data (p.size()
/// tuples, array order) and the per-snapshot `field_data`.
void write_particles_vtu(const std::filesystem::path& path, const Particles& p,
                         const FieldSet& field_data = {}, const FieldSet& extra = {},
                         const VtuOptions& options = {});

/// contacts.vtu: the disc centres as points and one line per touching contact with
/// contact_fields, plus `extra` cell data (in the order of touching_contacts(cl)) and `field_data`.
/// Write it between the force pass and the integration so the positions match the forces.
void write_contacts_vtu(const std::filesystem::path& path, const Particles& p, const ContactList& cl,
                        const FieldSet& field_data = {}, const FieldSet& extra = {},
                        const VtuOptions& options = {});

}  // namespace mdem::viz
