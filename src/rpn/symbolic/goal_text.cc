#include "rpn/symbolic/goal_text.h"

#include <fmt/format.h>

namespace rpn::symbolic {

namespace {

class Parser {
 public:
  Parser(const Domain& domain, std::string_view text) : domain_(domain), text_(text) {}

  Result<Goal> parse() {
    std::vector<Atom> atoms;
    skip_space();
    if (pos_ == text_.size()) return fail("expected an atom such as Open(door_red); the goal is empty");
    while (true) {
      auto atom = parse_atom();
      if (!atom.ok()) return atom.error();
      atoms.push_back(*atom);
      skip_space();
      if (pos_ == text_.size()) break;
      if (!eat("&") && !eat("\u2227")) return fail("expected '&' or the end of the goal");
      skip_space();
    }
    auto goal = Goal::make(domain_, std::move(atoms));
    if (!goal.ok()) return goal.error();
    return goal;
  }

 private:
  Result<Atom> parse_atom() {
    bool value = true;
    if (eat("!") || eat("\u00ac")) {
      value = false;
      skip_space();
    }
    const size_t name_pos = pos_;
    const std::string_view name = identifier();
    if (name.empty()) return fail("expected a predicate name such as Open");
    const auto pred = domain_.find_predicate(name);
    if (!pred) {
      return fail_at(name_pos, fmt::format("unknown predicate '{}' (valid: {})", name,
                                           domain_.predicate_names()));
    }
    skip_space();
    if (!eat("(")) return fail(fmt::format("expected '(' after '{}'", name));
    std::vector<ObjectId> args;
    while (true) {
      skip_space();
      const size_t arg_pos = pos_;
      const std::string_view arg = identifier();
      if (arg.empty()) return fail("expected an object name");
      const auto obj = domain_.find_object(arg);
      if (!obj) {
        return fail_at(arg_pos, fmt::format("unknown object '{}' (valid: {})", arg,
                                            domain_.object_names()));
      }
      args.push_back(*obj);
      skip_space();
      if (eat(")")) break;
      if (!eat(",")) return fail("expected ',' or ')'");
    }
    const int arity = domain_.predicate(*pred).arity;
    if (static_cast<int>(args.size()) != arity) {
      return fail_at(name_pos, fmt::format("'{}' takes {} object{}, got {}", name, arity,
                                           arity == 1 ? "" : "s", args.size()));
    }
    // A pair entity relates two different objects; the (i, i) rows exist only to keep the
    // entity layout dense (docs/decisions.md RL-8).
    if (arity == 2 && args[0] == args[1]) {
      return fail_at(name_pos, fmt::format("'{}' relates two different objects, got '{}' twice",
                                           name, domain_.object(args[0]).name));
    }
    const EntityId e = arity == 1 ? domain_.unary_entity(args[0])
                                  : domain_.pair_entity(args[0], args[1]);
    return Atom{e, *pred, value};
  }

  std::string_view identifier() {
    const size_t start = pos_;
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' ||
                      (c >= '0' && c <= '9' && pos_ > start);
      if (!ok) break;
      ++pos_;
    }
    return text_.substr(start, pos_ - start);
  }

  bool eat(std::string_view token) {
    if (text_.substr(pos_, token.size()) == token) {
      pos_ += token.size();
      return true;
    }
    return false;
  }

  void skip_space() {
    while (pos_ < text_.size() &&
           (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' || text_[pos_] == '\r'))
      ++pos_;
  }

  Error fail(const std::string& what) const { return fail_at(pos_, what); }
  Error fail_at(size_t pos, const std::string& what) const {
    if (pos >= text_.size()) return Error{fmt::format("goal: at the end: {}", what)};
    return Error{fmt::format("goal: column {}: {}", pos + 1, what)};
  }

  const Domain& domain_;
  std::string_view text_;
  size_t pos_ = 0;
};

}  // namespace

Result<Goal> parse_goal(const Domain& domain, std::string_view text) {
  return Parser(domain, text).parse();
}

std::string format_atom(const Domain& domain, const Atom& atom) {
  return fmt::format("{}{}({})", atom.value ? "" : "!", domain.predicate(atom.predicate).name,
                     domain.entity_name(atom.entity));
}

std::string format_goal(const Domain& domain, const Goal& goal) {
  std::string out;
  for (const Atom& a : goal.atoms()) {
    if (!out.empty()) out += " & ";
    out += format_atom(domain, a);
  }
  return out;
}

}  // namespace rpn::symbolic
