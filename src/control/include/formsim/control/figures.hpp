// A controller's own figures (summary.json's controller section, docs/controllers.md "Figures"): each a
// name, a value and how the team's figure of that name is made from every robot's. RobotController::Report()
// is per robot; summary.json has one number per figure for the team.
#pragma once
#include <concepts>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace formsim::control {

// How the team's figure is made from the robots' figures of the same name.
//   kSum  counts of events over the team: messages, QP solves, robot-steps (the default);
//   kMean, kMax, kMin  per-robot quantities whose team figure keeps their unit: the control steps on which
//         a robot did something (a sum of those would double with two robots), a rate, a worst case.
enum class Aggregate { kSum, kMean, kMax, kMin };
// "sum", "mean", "max", "min".
const char* AggregateName(Aggregate a);
// The inverse of AggregateName; nullopt for any other text.
std::optional<Aggregate> ParseAggregate(std::string_view name);

struct Figure {
  std::string name;
  double value = 0.0;
  Aggregate aggregate = Aggregate::kSum;

  Figure() = default;
  // {"name", value} and {"name", value, Aggregate::kMax}; any arithmetic value (a count, a size).
  template <class V>
    requires std::convertible_to<V, double>
  Figure(std::string n, V v, Aggregate a = Aggregate::kSum) : name(std::move(n)), value(static_cast<double>(v)), aggregate(a) {}
  friend bool operator==(const Figure&, const Figure&) = default;
};

// A controller's own figures, by name, in the order it reports them.
using Figures = std::vector<Figure>;

// The team's figures from every robot's Report() (`reports[i]` is robot i's): each name once, in the order
// it is first reported, made over the robots that report it with the Aggregate of the lowest-numbered
// one. Sums add in robot order from 0.0; the mean is that sum over the count. Every result keeps its
// Aggregate.
Figures AggregateOverTeam(std::span<const Figures> reports);

}  // namespace formsim::control
