#include "model/moments.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>

namespace saferoute::model {
namespace {

// A term's variables with their multiplicities, in ascending order.
std::vector<std::size_t> variables_of(const std::vector<int>& exponents) {
  std::vector<std::size_t> v;
  for (std::size_t i = 0; i < exponents.size(); ++i)
    v.insert(v.end(), static_cast<std::size_t>(exponents[i]), i);
  return v;
}

std::vector<int> exponents_of(const std::vector<std::size_t>& variables, std::size_t count) {
  std::vector<int> e(count, 0);
  for (std::size_t v : variables) ++e[v];
  return e;
}

// The cost of one matrix product of the staircase, in multiply-adds per sample: its
// entries plus the packing of both operands, which the kernel does for every product
// (weighed by timing groupings of the 165-term basis: fewer, larger products win until
// their extra entries outweigh the packing).
constexpr double kPackingWeight = 32.0;

}  // namespace

// Consecutive classes merged into the products of least cost (dynamic programming over the
// cut points): a merged product takes the R of its first class, the largest.
std::vector<GramFromMoments::Group> GramFromMoments::merged(const std::vector<Group>& classes) {
  const std::size_t c = classes.size();
  std::vector<double> best(c + 1, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> cut(c + 1, 0);
  best[0] = 0.0;
  for (std::size_t b = 1; b <= c; ++b) {
    for (std::size_t a = 0; a < b; ++a) {
      const double width = static_cast<double>(classes[b - 1].left_begin +
                                               classes[b - 1].left_count - classes[a].left_begin);
      const double height = static_cast<double>(classes[a].right_count);
      const double cost = best[a] + height * width + kPackingWeight * (height + width);
      if (cost < best[b]) {
        best[b] = cost;
        cut[b] = a;
      }
    }
  }
  std::vector<Group> groups;
  for (std::size_t b = c; b > 0; b = cut[b]) {
    const Group& head = classes[cut[b]];
    const Group& tail = classes[b - 1];
    groups.push_back(
        {head.left_begin, tail.left_begin + tail.left_count - head.left_begin, head.right_count});
  }
  std::reverse(groups.begin(), groups.end());
  return groups;
}

GramFromMoments::GramFromMoments(const PolynomialBasis& basis) : terms_(basis.size()) {
  const auto& exps = basis.exponents();
  const std::size_t vars = basis.variables();
  // First and last variable of each term; the constant has none (first = vars, last = -1).
  std::vector<long> first(terms_), last(terms_);
  for (std::size_t j = 0; j < terms_; ++j) {
    const auto v = variables_of(exps[j]);
    first[j] = v.empty() ? static_cast<long>(vars) : static_cast<long>(v.front());
    last[j] = v.empty() ? -1 : static_cast<long>(v.back());
  }
  left_order_.resize(terms_);
  std::iota(left_order_.begin(), left_order_.end(), Eigen::Index{0});
  right_order_ = left_order_;
  std::stable_sort(left_order_.begin(), left_order_.end(),
                   [&](Eigen::Index a, Eigen::Index b) { return last[a] < last[b]; });
  std::stable_sort(right_order_.begin(), right_order_.end(),
                   [&](Eigen::Index a, Eigen::Index b) { return first[a] > first[b]; });
  std::vector<Eigen::Index> left_position(terms_), right_position(terms_);
  for (std::size_t k = 0; k < terms_; ++k) {
    left_position[static_cast<std::size_t>(left_order_[k])] = static_cast<Eigen::Index>(k);
    right_position[static_cast<std::size_t>(right_order_[k])] = static_cast<Eigen::Index>(k);
  }

  for (std::size_t k = 0; k < terms_; ++k) {
    const auto j = static_cast<std::size_t>(right_order_[k]);
    left_columns_.push_back(right_position[static_cast<std::size_t>(left_order_[k])]);
    parent_columns_.push_back(right_position[basis.parent(j)]);
    variables_.push_back(static_cast<Eigen::Index>(basis.variable(j)));
    // A term's parent (its last variable taken away) keeps its first variable and comes
    // earlier in R's order, unless it is the constant, which comes first.
    if (k > 0 && parent_columns_.back() >= static_cast<Eigen::Index>(k))
      throw std::logic_error("GramFromMoments: a term before its parent");
  }

  // Classes of L by their last variable t (the constant first), each with the terms that
  // use no variable before t as its R.
  std::vector<Group> classes;
  for (std::size_t k = 0; k < terms_;) {
    const long t = last[static_cast<std::size_t>(left_order_[k])];
    std::size_t end = k;
    while (end < terms_ && last[static_cast<std::size_t>(left_order_[end])] == t) ++end;
    const auto right = static_cast<Eigen::Index>(
        std::count_if(first.begin(), first.end(), [&](long f) { return f >= t; }));
    classes.push_back({static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(end - k), right});
    k = end;
  }
  groups_ = merged(classes);

  // Each Gram entry's moment: split the sorted variables of e_i + e_j in half.
  const std::map<std::vector<int>, std::size_t> index = term_index(basis);
  for (std::size_t j = 0; j < terms_; ++j) {
    for (std::size_t i = j; i < terms_; ++i) {
      std::vector<int> sum = exps[i];
      for (std::size_t v = 0; v < vars; ++v) sum[v] += exps[j][v];
      const auto v = variables_of(sum);
      const auto half = static_cast<std::ptrdiff_t>((v.size() + 1) / 2);
      const std::size_t a = index.at(exponents_of({v.begin(), v.begin() + half}, vars));
      const std::size_t b = index.at(exponents_of({v.begin() + half, v.end()}, vars));
      const Eigen::Index col = left_position[a];
      std::size_t g = 0;
      while (col >= groups_[g].left_begin + groups_[g].left_count) ++g;
      if (right_position[b] >= groups_[g].right_count)
        throw std::logic_error("GramFromMoments: a moment outside its product");
      lower_.push_back({g, right_position[b], col - groups_[g].left_begin});
    }
  }
}

void GramFromMoments::evaluate(const Eigen::Ref<const Eigen::MatrixXd>& z,
                               Eigen::Ref<Eigen::MatrixXd> phi) const {
  phi.col(0).setOnes();
  for (std::size_t k = 1; k < terms_; ++k) {
    phi.col(static_cast<Eigen::Index>(k)) =
        phi.col(parent_columns_[k]).cwiseProduct(z.col(variables_[k]));
  }
}

GramFromMoments::Sums GramFromMoments::zero() const {
  Sums s;
  for (const Group& g : groups_)
    s.blocks.push_back(Eigen::MatrixXd::Zero(g.right_count, g.left_count));
  return s;
}

void GramFromMoments::add(const Eigen::Ref<const Eigen::MatrixXd>& phi,
                          const Eigen::Ref<const Eigen::VectorXd>& w, Sums& sums) const {
  const Eigen::Index n = phi.rows(), m = static_cast<Eigen::Index>(terms_);
  if (sums.left.rows() < n) sums.left.resize(n, m);
  auto left = sums.left.topRows(n);
  for (Eigen::Index k = 0; k < m; ++k)
    left.col(k) = phi.col(left_columns_[static_cast<std::size_t>(k)]).cwiseProduct(w);
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    sums.blocks[g].noalias() += phi.leftCols(groups_[g].right_count).transpose() *
                                left.middleCols(groups_[g].left_begin, groups_[g].left_count);
  }
}

void GramFromMoments::accumulate(const Sums& from, Sums& into) {
  for (std::size_t g = 0; g < from.blocks.size(); ++g) into.blocks[g] += from.blocks[g];
}

Eigen::MatrixXd GramFromMoments::gram(const Sums& sums) const {
  const auto m = static_cast<Eigen::Index>(terms_);
  Eigen::MatrixXd g(m, m);
  std::size_t k = 0;
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = j; i < m; ++i, ++k) {
      const Entry& e = lower_[k];
      g(i, j) = g(j, i) = sums.blocks[e.group](e.row, e.col);
    }
  }
  return g;
}

}  // namespace saferoute::model
