// The biaxial protocol (biaxial/, mdem/biaxial/*.hpp), piece by piece, against independent
// expectations: the pair classes it gives the contact list, ...
#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>
#include <vector>

#include "mdem/biaxial/pair_classes.hpp"
#include "mdem/contacts.hpp"
#include "mdem/particles.hpp"

namespace mdem {
namespace {

TEST(BiaxialPairClasses, MembraneLinkNeighboursExcludedMembraneInnerIsBoundary) {
  const PairClasses classes = biaxial_pair_classes();
  Particles p;
  const std::uint32_t in0 = p.add(0.0, 0.0, 5e-3, 2600.0);
  const std::uint32_t in1 = p.add(0.01, 0.0, 5e-3, 2600.0);
  std::uint32_t left[4], right[3];
  for (int k = 0; k < 4; ++k) left[k] = p.add(-0.02, 0.016 * k, 8e-3, 2600.0, Group::membrane_left, k);
  for (int k = 0; k < 3; ++k) right[k] = p.add(0.05, 0.016 * k, 8e-3, 2600.0, Group::membrane_right, k);
  auto cls = [&](std::uint32_t a, std::uint32_t b) {
    const PairClass c = classes.of(p, p.index_of[a], p.index_of[b]);
    EXPECT_EQ(c, classes.of(p, p.index_of[b], p.index_of[a])) << "symmetric";
    return c;
  };
  EXPECT_EQ(cls(in0, in1), PairClass::specimen);
  EXPECT_EQ(cls(in0, left[0]), PairClass::boundary);
  EXPECT_EQ(cls(left[2], in1), PairClass::boundary);
  EXPECT_EQ(cls(in1, right[1]), PairClass::boundary);
  EXPECT_EQ(cls(left[0], left[1]), PairClass::excluded);  // linked neighbours
  EXPECT_EQ(cls(left[2], left[1]), PairClass::excluded);
  EXPECT_EQ(cls(right[1], right[2]), PairClass::excluded);
  EXPECT_EQ(cls(left[0], left[2]), PairClass::boundary);  // same chain, not neighbours
  EXPECT_EQ(cls(left[0], left[3]), PairClass::boundary);
  EXPECT_EQ(cls(left[1], right[0]), PairClass::boundary);  // positions 1 and 0 of two chains
  EXPECT_EQ(cls(left[0], right[0]), PairClass::boundary);
  // the same after a reorder of the arrays: the classes follow the discs
  std::vector<std::uint32_t> order(p.size());
  std::iota(order.rbegin(), order.rend(), 0u);
  p.permute(order);
  EXPECT_EQ(cls(left[0], left[1]), PairClass::excluded);
  EXPECT_EQ(cls(in0, left[0]), PairClass::boundary);
  EXPECT_EQ(cls(in0, in1), PairClass::specimen);

  // the list: excluded pairs are dropped, specimen pairs first, then boundary pairs
  std::vector<PairIndex> pairs;
  for (std::uint32_t a = 0; a < p.size(); ++a)
    for (std::uint32_t b = 0; b < p.size(); ++b)
      if (p.id[a] < p.id[b]) pairs.push_back({a, b});
  ContactList cl;
  cl.rebuild(p, pairs, classes);
  const std::size_t n_excluded = 3 + 2;  // links of the two chains
  EXPECT_EQ(cl.size(), pairs.size() - n_excluded);
  EXPECT_EQ(cl.n_specimen, 1u);
  EXPECT_EQ(cl.key[0], contact_key(in0, in1));
  for (std::size_t c = 0; c < cl.size(); ++c) {
    EXPECT_LT(p.id[cl.i[c]], p.id[cl.j[c]]);
    EXPECT_EQ(cl.key[c], contact_key(p.id[cl.i[c]], p.id[cl.j[c]]));
    EXPECT_NE(classes.of(p, cl.i[c], cl.j[c]), PairClass::excluded);
    EXPECT_EQ(classes.of(p, cl.i[c], cl.j[c]) == PairClass::specimen, c < cl.n_specimen);
  }
}

}  // namespace
}  // namespace mdem
