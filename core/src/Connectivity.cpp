#include "pipescan/core/Connectivity.hpp"

namespace pipescan::core {

const char* connectivityName(Connectivity c) {
  switch (c) {
    case Connectivity::kThreePipes:
      return "3 pipes (2 collinear + 1 orthogonal)";
    case Connectivity::kTwoOrthogonal:
      return "2 orthogonal pipes";
    case Connectivity::kTwoCollinear:
      return "2 collinear pipes";
    case Connectivity::kOneOrNone:
      return "1 or no pipe";
  }
  return "?";
}

std::optional<Connectivity> parseConnectivity(const std::string& name) {
  for (auto c : {Connectivity::kThreePipes, Connectivity::kTwoOrthogonal,
                 Connectivity::kTwoCollinear, Connectivity::kOneOrNone})
    if (name == connectivityName(c)) return c;
  return std::nullopt;
}

Connectivity connectivityGroup(int pipes, bool collinear) {
  if (pipes >= 3) return Connectivity::kThreePipes;
  if (pipes == 2) return collinear ? Connectivity::kTwoCollinear : Connectivity::kTwoOrthogonal;
  return Connectivity::kOneOrNone;
}

}  // namespace pipescan::core
