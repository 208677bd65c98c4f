#include "mdem/viz/fields.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <utility>

namespace mdem::viz {

namespace {

[[noreturn]] void bad(const std::string& name, const std::string& why) {
  throw std::invalid_argument("field '" + name + "': " + why);
}

std::pair<std::int64_t, std::int64_t> range_of(IntWidth w) {
  switch (w) {
    case IntWidth::u8: return {0, 255};
    case IntWidth::i32:
      return {std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()};
    case IntWidth::i64: break;
  }
  return {std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max()};
}

const char* width_name(IntWidth w) {
  switch (w) {
    case IntWidth::u8: return "UInt8";
    case IntWidth::i32: return "Int32";
    case IntWidth::i64: return "Int64";
  }
  return "?";
}

Field real_field(std::string name, int components, std::string doc) {
  Field f;
  f.name = std::move(name);
  f.components = components;
  f.doc = std::move(doc);
  return f;
}

template <class T>
Field int_field(std::string name, std::span<const T> v, std::string doc, IntWidth w) {
  Field f;
  f.name = std::move(name);
  f.ints.assign(v.begin(), v.end());
  f.integer = true;
  f.width = w;
  f.doc = std::move(doc);
  return f;
}

}  // namespace

bool is_valid_field_name(std::string_view name) {
  if (name.empty()) return false;
  auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  auto digit = [](char c) { return c >= '0' && c <= '9'; };
  if (!alpha(name.front())) return false;
  return std::all_of(name.begin(), name.end(), [&](char c) { return alpha(c) || digit(c); });
}

FieldSet& FieldSet::add(Field f) {
  if (!is_valid_field_name(f.name))
    bad(f.name, "the name must match [A-Za-z_][A-Za-z0-9_]*");
  if (find(f.name) != nullptr) bad(f.name, "a field of that name is already in the set");
  if (f.components < 1) bad(f.name, "components must be >= 1, got " + std::to_string(f.components));
  if (f.integer ? !f.values.empty() : !f.ints.empty())
    bad(f.name, "data in both values and ints; an integer field uses ints only, a real one values only");
  const std::size_t n = f.size();
  const auto comps = static_cast<std::size_t>(f.components);
  if (n % comps != 0)
    bad(f.name, std::to_string(n) + " numbers are not a whole number of " + std::to_string(comps) +
                    "-component tuples");
  if (tuples_ && n / comps != *tuples_)
    bad(f.name, std::to_string(n / comps) + " tuples, the set needs " + std::to_string(*tuples_));
  if (f.integer) {
    const auto [lo, hi] = range_of(f.width);
    for (std::size_t k = 0; k < f.ints.size(); ++k)
      if (f.ints[k] < lo || f.ints[k] > hi)
        bad(f.name, "value " + std::to_string(f.ints[k]) + " at index " + std::to_string(k) +
                        " does not fit " + width_name(f.width));
  }
  if (f.doc.find('\n') != std::string::npos) bad(f.name, "the doc must be one line");
  fields_.push_back(std::move(f));
  return *this;
}

FieldSet& FieldSet::add_scalar(std::string name, std::span<const double> v, std::string doc) {
  Field f = real_field(std::move(name), 1, std::move(doc));
  f.values.assign(v.begin(), v.end());
  return add(std::move(f));
}

FieldSet& FieldSet::add_scalar(std::string name, double v, std::string doc) {
  return add_scalar(std::move(name), std::span<const double>(&v, 1), std::move(doc));
}

FieldSet& FieldSet::add_vector2(std::string name, std::span<const double> x, std::span<const double> y,
                                std::string doc) {
  if (x.size() != y.size())
    bad(name, "x has " + std::to_string(x.size()) + " values, y has " + std::to_string(y.size()));
  Field f = real_field(std::move(name), 3, std::move(doc));
  f.values.resize(3 * x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    f.values[3 * k] = x[k];
    f.values[3 * k + 1] = y[k];
    f.values[3 * k + 2] = 0.0;
  }
  return add(std::move(f));
}

FieldSet& FieldSet::add_tensor2(std::string name, std::span<const double> xx, std::span<const double> xy,
                                std::span<const double> yx, std::span<const double> yy, std::string doc) {
  const std::size_t n = xx.size();
  if (xy.size() != n || yx.size() != n || yy.size() != n)
    bad(name, "the four components have different lengths (xx " + std::to_string(n) + ", xy " +
                  std::to_string(xy.size()) + ", yx " + std::to_string(yx.size()) + ", yy " +
                  std::to_string(yy.size()) + ")");
  Field f = real_field(std::move(name), 9, std::move(doc));
  f.values.assign(9 * n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    double* t = &f.values[9 * k];
    t[0] = xx[k];
    t[1] = xy[k];
    t[3] = yx[k];
    t[4] = yy[k];
  }
  return add(std::move(f));
}

FieldSet& FieldSet::add_int(std::string name, std::span<const std::int64_t> v, std::string doc, IntWidth w) {
  return add(int_field(std::move(name), v, std::move(doc), w));
}
FieldSet& FieldSet::add_int(std::string name, std::span<const std::int32_t> v, std::string doc, IntWidth w) {
  return add(int_field(std::move(name), v, std::move(doc), w));
}
FieldSet& FieldSet::add_int(std::string name, std::span<const std::uint32_t> v, std::string doc, IntWidth w) {
  return add(int_field(std::move(name), v, std::move(doc), w));
}
FieldSet& FieldSet::add_int(std::string name, std::span<const std::uint8_t> v, std::string doc, IntWidth w) {
  return add(int_field(std::move(name), v, std::move(doc), w));
}
FieldSet& FieldSet::add_int(std::string name, std::int64_t v, std::string doc, IntWidth w) {
  return add_int(std::move(name), std::span<const std::int64_t>(&v, 1), std::move(doc), w);
}

const Field* FieldSet::find(std::string_view name) const {
  for (const Field& f : fields_)
    if (f.name == name) return &f;
  return nullptr;
}

void FieldSet::check_tuples(std::size_t n, std::string_view what) const {
  for (const Field& f : fields_)
    if (f.tuples() != n)
      throw std::invalid_argument("field '" + f.name + "' of the " + std::string(what) + " has " +
                                  std::to_string(f.tuples()) + " tuples, expected " + std::to_string(n));
}

std::string fields_doc_markdown(const FieldSet& fields) {
  std::string s = "| name | type | components | doc |\n|---|---|---|---|\n";
  for (const Field& f : fields.fields()) {
    std::string doc;
    for (char c : f.doc) {
      if (c == '|') doc += "\\|";
      else doc += c;
    }
    const char* type = f.integer ? width_name(f.width) : "Float64";
    std::string comps = std::to_string(f.components);
    if (f.components == 3) comps += " (vector x y z)";
    if (f.components == 9) comps += " (tensor, row-major xx xy xz yx yy yz zx zy zz)";
    s += "| `" + f.name + "` | " + type + " | " + comps + " | " + doc + " |\n";
  }
  return s;
}

}  // namespace mdem::viz
