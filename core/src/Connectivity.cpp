#include "pipescan/core/Connectivity.hpp"

#include "pipescan/core/NameTable.hpp"

namespace pipescan::core {

namespace {

constexpr Named<Connectivity> kConnectivityNames[] = {
    {Connectivity::kThreePipes, "3 pipes (2 collinear + 1 orthogonal)"},
    {Connectivity::kTwoOrthogonal, "2 orthogonal pipes"},
    {Connectivity::kTwoCollinear, "2 collinear pipes"},
    {Connectivity::kOneOrNone, "1 or no pipe"},
};

}  // namespace

const char* connectivityName(Connectivity c) {
  return nameOf(kConnectivityNames, c);
}

std::optional<Connectivity> parseConnectivity(const std::string& name) {
  return valueNamed(kConnectivityNames, name);
}

Connectivity connectivityGroup(int pipes, bool collinear) {
  if (pipes >= 3) return Connectivity::kThreePipes;
  if (pipes == 2) return collinear ? Connectivity::kTwoCollinear : Connectivity::kTwoOrthogonal;
  return Connectivity::kOneOrNone;
}

}  // namespace pipescan::core
