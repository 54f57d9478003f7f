#include "rpn/symbolic/domain.h"

#include <gtest/gtest.h>

#include "support/domains.h"

namespace rpn::symbolic {
namespace {

TEST(Domain, UnaryDomainHasOneEntityPerObject) {
  auto d = rpn::testing::doors_domain({"red", "blue"});
  EXPECT_EQ(d->num_objects(), 4);
  EXPECT_EQ(d->num_entities(), 4);
  EXPECT_EQ(d->num_predicates(), 5);
  EXPECT_FALSE(d->has_pair_entities());
  EXPECT_EQ(d->entity_name(2), "door_blue");
}

TEST(Domain, BinaryPredicateAddsAllOrderedPairsIMajor) {
  auto d = rpn::testing::kitchenette_domain();
  EXPECT_EQ(d->num_entities(), 3 + 9);
  // (i, j) at N + i*N + j, self pairs included (S4).
  EXPECT_EQ(d->pair_entity(0, 1), 3 + 0 * 3 + 1);
  EXPECT_EQ(d->pair_entity(2, 2), 3 + 2 * 3 + 2);
  EXPECT_EQ(d->entity_name(d->pair_entity(0, 1)), "tomato, pot");
  EXPECT_EQ(d->entity_objects(d->pair_entity(1, 2)), (std::vector<ObjectId>{1, 2}));
}

TEST(Domain, LookupsByTextAndCodeName) {
  auto d = rpn::testing::doors_domain({"red", "blue"});
  EXPECT_EQ(d->find_predicate("Open"), 1);
  EXPECT_EQ(d->find_predicate("is_open"), 1);
  EXPECT_FALSE(d->find_predicate("open").has_value());
  EXPECT_EQ(d->find_object("key_blue"), 3);
}

TEST(Domain, RejectsBadSpecs) {
  DomainSpec s;
  s.name = "x";
  s.types = {"t"};
  s.objects = {{"a", "t"}, {"a", "t"}};
  s.predicates = {{"P", "p", 1}};
  EXPECT_FALSE(Domain::create(s).ok());  // duplicate object
  s.objects = {{"a", "u"}};
  EXPECT_FALSE(Domain::create(s).ok());  // undeclared type
  s.objects = {{"a", "t"}};
  s.predicates = {{"P", "p", 3}};
  EXPECT_FALSE(Domain::create(s).ok());  // arity 3
}

TEST(Domain, FromJson) {
  auto d = Domain::from_json(R"({"name":"j","types":["door"],
      "objects":[{"name":"door_red","type":"door"}],
      "predicates":[{"name":"Open","code":"is_open","arity":1}]})");
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ((*d)->num_entities(), 1);
  auto bad = Domain::from_json(R"({"name":"j","colour":1})");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("colour"), std::string::npos);
  EXPECT_FALSE(Domain::from_json("{not json").ok());
}

}  // namespace
}  // namespace rpn::symbolic
