#pragma once
/// \file pair_columns.hpp
/// The per-pair quantities of a listed pair, described once. The pair list,
/// the ghost subsets and the kernel's view hold them as columns of the same
/// names (vectors or pointers), and every copy, resize and prefetch goes
/// through for_each_column. A new per-pair history is a member here and a
/// line in for_each_column; its law sets and advances it.

#include <cstddef>
#include <type_traits>

namespace cgdem {

/// The threshold of a listed pair without an intact bond (a real threshold is >= 0).
inline constexpr double kNoBond = -1.0;

/// One column per per-pair quantity, so that the pair kernel reads each with
/// vector loads. `Column` is std::vector<double> where the data live, and
/// double* in the kernel's view of them.
template <class Column>
struct PairColumns {
  Column contact_distance;  ///< (D_i + D_j) / 2
  Column rest_gap;          ///< delta_0 of the bond (0 without one)
  /// 2 G l / E_p of the bond while it is intact; kNoBond without one or once
  /// it broke (one column for both: one stream less for the pair kernel).
  Column threshold;
  Column sb_x, sb_y, sb_z;  ///< s_b of the bond
  Column sc_x, sc_y, sc_z;  ///< the contact's tangential spring s_c
};

/// Tags of for_each_column: a column the kernel only reads, or one it advances.
struct PairConstant {};
struct PairHistory {};

/// Calls f(tag, a.c, b.c, ...) for every column c of the PairColumns a, b, ...
/// (tag: PairConstant or PairHistory), in the order of the members.
template <class F, class... Columns>
constexpr void for_each_column(F&& f, Columns&&... c) {
  f(PairConstant{}, c.contact_distance...);
  f(PairConstant{}, c.rest_gap...);
  f(PairHistory{}, c.threshold...);
  f(PairHistory{}, c.sb_x...);
  f(PairHistory{}, c.sb_y...);
  f(PairHistory{}, c.sb_z...);
  f(PairHistory{}, c.sc_x...);
  f(PairHistory{}, c.sc_y...);
  f(PairHistory{}, c.sc_z...);
}

/// How many columns carry the tag `Tag` (PairConstant or PairHistory).
template <class Tag>
constexpr std::size_t count_columns() {
  PairColumns<char> c{};
  std::size_t n = 0;
  for_each_column(
      [&n](auto tag, char) {
        if constexpr (std::is_same_v<decltype(tag), Tag>) ++n;
      },
      c);
  return n;
}
// A member that for_each_column leaves out would be neither copied nor prefetched.
static_assert(count_columns<PairConstant>() + count_columns<PairHistory>() ==
                  sizeof(PairColumns<char>),
              "every member of PairColumns must be listed in for_each_column");

}  // namespace cgdem
