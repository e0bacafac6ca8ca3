#include <cmath>

#include "range_coder.h"

namespace dmc {

namespace {
struct CostTable {
  float v[4097];
  CostTable() {
    for (int i = 0; i <= 4096; ++i) v[i] = float(-std::log2((i < 1 ? 0.5 : i) / 4096.0));
  }
};
}  // namespace

double BitCost::cost_of(uint32_t p) {
  static const CostTable table;
  return table.v[(p + 4) >> 3];
}

}  // namespace dmc
