// The paper's attention HMM (Section III): a two-state homogeneous Markov chain z_n
// (attentive, distracted) with initial distribution pi and transition matrix A.
// Attentive: y_n ~ N(f_n, sigma^2), f_n = beta' phi(x_n). Distracted: y_n ~ sum_k c_k
// N(mu_k, sigma_k^2). Sequences (subjects) are independent; pi applies at each one's start.
//
// The recursions work on one subject at a time, given the two emission log-densities per
// sample, with per-sample scaling (the forward variables are normalised at every step and
// the log-likelihood is the sum of the logs of the scale factors): no underflow however
// long the sequence.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace saferoute::model {

enum State : std::size_t { kAttentive = 0, kDistracted = 1 };

struct MixtureComponent {
  double weight = 0.0;
  double mean = 0.0;
  double sd = 1.0;
};

using Matrix2 = std::array<std::array<double, 2>, 2>;

struct HmmParameters {
  Eigen::VectorXd beta;
  double sigma = 0.5;
  std::array<double, 2> initial{0.5, 0.5};
  Matrix2 transition{{{0.5, 0.5}, {0.5, 0.5}}};
  std::vector<MixtureComponent> mixture;
};

double log_normal_density(double y, double mean, double sd);

// The two emission log-densities with their constants (logs of weights and s.d.s)
// computed once: the E-step evaluates them for every sample.
class EmissionModel {
 public:
  explicit EmissionModel(const HmmParameters& p);
  double log_attentive(double y, double f) const {
    const double u = (y - f) * inv_sigma_;
    return attentive_const_ - 0.5 * u * u;
  }
  // With `responsibilities`, also the posterior r_k of each component given y.
  double log_distracted(double y, std::span<double> responsibilities = {}) const;

 private:
  double attentive_const_, inv_sigma_;
  std::vector<double> const_, inv_sd_, mean_;
};

// Emission log-densities of one sequence: log p(y_n | z_n = attentive) and distracted.
struct Emissions {
  std::span<const double> attentive;
  std::span<const double> distracted;
  std::size_t size() const { return attentive.size(); }
};

// The scaled forward recursion, one sample at a time: after each step the filtered
// P(z_n = attentive | y_1 .. y_n) and the log-likelihood of the sequence so far, in O(1)
// per sample. What a live tracker runs, and the forward pass of the recursions below.
class ForwardFilter {
 public:
  explicit ForwardFilter(const HmmParameters& p) : p_(&p) {}
  // A new sequence: pi applies at the next sample.
  void restart() {
    started_ = false;
    log_likelihood_ = 0.0;
  }
  struct Step {
    std::array<double, 2> emission;  // b_n, scaled so that its larger entry is 1
    double scale;                    // c_n, the normaliser of the forward variables
  };
  // The next sample's emission log-densities, attentive and distracted.
  Step step(double log_attentive, double log_distracted);
  const std::array<double, 2>& alpha() const { return alpha_; }  // normalised to sum 1
  double attentive() const { return alpha_[0]; }
  double log_likelihood() const { return log_likelihood_; }

 private:
  const HmmParameters* p_;
  bool started_ = false;
  std::array<double, 2> alpha_{0.0, 0.0};
  double log_likelihood_ = 0.0;
};

// Forward-backward on one sequence. Writes the posteriors gamma_n(attentive) into
// `p_attentive` (gamma_n(distracted) = 1 - it), adds the expected transition counts
// sum_n xi_n(i, j) to `transitions`, and returns the sequence's log-likelihood.
double forward_backward(const Emissions& e, const HmmParameters& p, std::span<double> p_attentive,
                        Matrix2& transitions);

// The forward algorithm alone: the sequence's log-likelihood.
double forward_log_likelihood(const Emissions& e, const HmmParameters& p);

// The most probable state sequence (Viterbi, in log space): 1 attentive, 0 distracted.
std::vector<std::uint8_t> viterbi(const Emissions& e, const HmmParameters& p);

}  // namespace saferoute::model
