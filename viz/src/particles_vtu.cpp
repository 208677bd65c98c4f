#include "mdem/viz/particles_vtu.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace mdem::viz {

namespace {

// Appends the fields of `extra` to `base`; a name clash throws (naming the field).
void merge(FieldSet& base, const FieldSet& extra) {
  for (const Field& f : extra.fields()) base.add(f);
}

}  // namespace

FieldSet particle_fields(const Particles& p) {
  const std::size_t n = p.size();
  std::vector<std::uint8_t> membrane(n);
  for (std::size_t k = 0; k < n; ++k) membrane[k] = p.is_inner(k) ? 0 : 1;
  FieldSet f(n);
  f.add_int("id", p.id, "global disc id, stable for the whole run (-)");
  f.add_scalar("radius", p.radius, "disc radius (m)");
  f.add_vector2("velocity", p.vx, p.vy,
                "velocity (m/s), (vx, vy, 0); x lateral = paper's x2, y vertical = paper's x1; "
                "leapfrog half-step value");
  f.add_scalar("angular_velocity", p.omega, "angular velocity (rad/s), counter-clockwise positive");
  f.add_scalar("rotation", p.theta,
               "cumulative rotation since the reference assembly (rad), counter-clockwise positive");
  f.add_int("tracer", p.tracer, "1 for a tracer disc (the paper's black discs, Fig. 5 and 7), else 0");
  f.add_int("membrane", std::span<const std::uint8_t>(membrane),
            "1 for a membrane (flexible lateral boundary) disc, 0 for a specimen disc");
  f.add_int("group", p.group, "0 specimen (inner), 1 left membrane, 2 right membrane");
  return f;
}

namespace {

// The result arrays of the last force pass must cover every pair.
void check_contact_list(const ContactList& cl) {
  const std::size_t n = cl.size();
  for (std::size_t m : {cl.j.size(), cl.fx.size(), cl.fy.size(), cl.fn.size(), cl.ft.size(), cl.moment.size(),
                        cl.state.size()})
    if (m != n)
      throw std::invalid_argument("contact list: the result arrays do not match its " + std::to_string(n) +
                                  " pairs (no force pass since the last rebuild?)");
  if (cl.n_specimen > n) throw std::invalid_argument("contact list: n_specimen beyond the number of pairs");
}

}  // namespace

ContactLines touching_contacts(const ContactList& cl) {
  check_contact_list(cl);
  ContactLines lines;
  for (const std::uint32_t c : cl.contacts_in_key_order()) {  // not the arrays' order
    if ((cl.state[c] & ContactState::touching) == 0) continue;
    lines.a.push_back(cl.i[c]);
    lines.b.push_back(cl.j[c]);
    lines.contact.push_back(static_cast<std::uint32_t>(c));
  }
  return lines;
}

FieldSet contact_fields(const Particles& p, const ContactList& cl, const ContactLines& lines) {
  check_contact_list(cl);
  const std::size_t n = lines.size();
  std::vector<double> fn(n), ft(n), moment(n), fx(n), fy(n), length(n);
  std::vector<std::uint8_t> sliding(n), rolling_slip(n), boundary(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t c = lines.contact[k];
    if (c >= cl.size()) throw std::out_of_range("contact_fields: contact index beyond the contact list");
    fn[k] = cl.fn[c];
    ft[k] = cl.ft[c];
    moment[k] = cl.moment[c];
    fx[k] = cl.fx[c];
    fy[k] = cl.fy[c];
    sliding[k] = (cl.state[c] & ContactState::sliding) != 0 ? 1 : 0;
    rolling_slip[k] = (cl.state[c] & ContactState::rolling_slip) != 0 ? 1 : 0;
    boundary[k] = c >= cl.n_specimen ? 1 : 0;
    const std::uint32_t i = cl.i[c], j = cl.j[c];
    if (i >= p.size() || j >= p.size())
      throw std::out_of_range("contact_fields: contact " + std::to_string(c) + " refers to a disc beyond the " +
                              std::to_string(p.size()) + " particles");
    length[k] = std::hypot(p.x[j] - p.x[i], p.y[j] - p.y[i]);
  }
  FieldSet f(n);
  f.add_scalar("normal_force", fn,
               "normal contact force (N per m thickness), compression positive (>= 0: no tension)");
  f.add_scalar("shear_force", ft,
               "shear force on the higher-id disc j along t = (-n_y, n_x), n the unit normal from the "
               "lower-id disc i to j (N per m thickness); positive: counter-clockwise about i");
  f.add_scalar("rolling_moment", moment,
               "rolling-resistance moment on the lower-id disc i (N m per m thickness), "
               "counter-clockwise positive; disc j gets its negative");
  f.add_vector2("force", fx, fy,
                "total contact force on the higher-id disc j, (fx, fy, 0) (N per m thickness); "
                "x lateral, y vertical = paper's x1");
  f.add_int("sliding", std::span<const std::uint8_t>(sliding),
            "1 if the shear spring is at the Coulomb limit (sliding), else 0");
  f.add_int("rolling_slip", std::span<const std::uint8_t>(rolling_slip),
            "1 if the rolling spring is at its limit (rolling slip), else 0");
  f.add_int("boundary", std::span<const std::uint8_t>(boundary),
            "1 for a contact with a membrane disc (frictionless boundary contact), 0 specimen-specimen");
  f.add_scalar("branch_length", length, "distance between the two disc centres at writing time (m)");
  return f;
}

void write_particles_vtu(const std::filesystem::path& path, const Particles& p, const FieldSet& field_data,
                         const FieldSet& extra, const VtuOptions& options) {
  FieldSet point_data = particle_fields(p);
  merge(point_data, extra);
  write_points_vtu(path, p.x, p.y, point_data, field_data, options);
}

void write_contacts_vtu(const std::filesystem::path& path, const Particles& p, const ContactList& cl,
                        const FieldSet& field_data, const FieldSet& extra, const VtuOptions& options) {
  const ContactLines lines = touching_contacts(cl);
  FieldSet cell_data = contact_fields(p, cl, lines);
  merge(cell_data, extra);
  write_lines_vtu(path, p.x, p.y, lines.a, lines.b, cell_data, field_data, FieldSet{}, options);
}

}  // namespace mdem::viz
