#include "core/disjoint_set.h"

#include <gtest/gtest.h>

namespace bodyskin {
namespace {

TEST(DisjointSet, EachStartsAlone) {
  DisjointSet d(4);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(d.find(i), i);
}

TEST(DisjointSet, UniteIntoKeepsTheFirstSetsRoot) {
  DisjointSet d(5);
  d.unite_into(3, 1);  // 1 joins 3
  d.unite_into(4, 3);  // {1, 3} joins 4
  EXPECT_EQ(d.find(1), 4);
  EXPECT_EQ(d.find(3), 4);
  EXPECT_EQ(d.find(4), 4);
  EXPECT_EQ(d.find(0), 0);
  d.unite_into(1, 1);  // the same set: nothing changes
  EXPECT_EQ(d.find(1), 4);
}

TEST(DisjointSet, UniteSmallerKeepsTheSmallerRoot) {
  DisjointSet d(6);
  d.unite_smaller(5, 2);
  d.unite_smaller(4, 5);  // {2, 5} and {4}: root 2
  d.unite_smaller(3, 0);
  EXPECT_EQ(d.find(4), 2);
  EXPECT_EQ(d.find(5), 2);
  EXPECT_EQ(d.find(3), 0);
  d.unite_smaller(4, 3);  // {2, 4, 5} and {0, 3}: root 0
  for (int i : {0, 2, 3, 4, 5}) EXPECT_EQ(d.find(i), 0);
  EXPECT_EQ(d.find(1), 1);
}

TEST(DisjointSet, LongChainsAreFoundAndShortened) {
  constexpr int n = 100000;
  DisjointSet d(n);
  for (int i = 1; i < n; ++i) d.unite_into(i, i - 1);  // a chain: the last is the root
  EXPECT_EQ(d.find(0), n - 1);
  EXPECT_EQ(d.find(n / 2), n - 1);
}

}  // namespace
}  // namespace bodyskin
