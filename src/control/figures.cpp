#include "formsim/control/figures.hpp"

#include <algorithm>

namespace formsim::control {

const char* AggregateName(Aggregate a) {
  switch (a) {
    case Aggregate::kSum: return "sum";
    case Aggregate::kMean: return "mean";
    case Aggregate::kMax: return "max";
    case Aggregate::kMin: return "min";
  }
  return "?";
}

std::optional<Aggregate> ParseAggregate(std::string_view name) {
  for (Aggregate a : {Aggregate::kSum, Aggregate::kMean, Aggregate::kMax, Aggregate::kMin})
    if (name == AggregateName(a)) return a;
  return std::nullopt;
}

Figures AggregateOverTeam(std::span<const Figures> reports) {
  struct Acc {
    Figure figure;  // name, the first reporter's Aggregate, the sum (kSum, kMean) or the extreme so far
    int count = 0;
  };
  std::vector<Acc> acc;
  for (const Figures& robot : reports) {
    for (const Figure& f : robot) {
      auto it = std::find_if(acc.begin(), acc.end(), [&](const Acc& a) { return a.figure.name == f.name; });
      if (it == acc.end()) {
        const double start = f.aggregate == Aggregate::kSum || f.aggregate == Aggregate::kMean ? 0.0 : f.value;
        acc.push_back({Figure(f.name, start, f.aggregate), 0});
        it = acc.end() - 1;
      }
      Figure& a = it->figure;
      switch (a.aggregate) {
        case Aggregate::kSum:
        case Aggregate::kMean: a.value += f.value; break;
        case Aggregate::kMax: a.value = std::max(a.value, f.value); break;
        case Aggregate::kMin: a.value = std::min(a.value, f.value); break;
      }
      ++it->count;
    }
  }
  Figures out;
  out.reserve(acc.size());
  for (Acc& a : acc) {
    if (a.figure.aggregate == Aggregate::kMean) a.figure.value /= static_cast<double>(a.count);
    out.push_back(std::move(a.figure));
  }
  return out;
}

}  // namespace formsim::control
