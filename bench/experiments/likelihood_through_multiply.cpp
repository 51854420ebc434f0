// Experiment (docs/mail-robot.md, "Why netX and netY do not learn"): how fast does a likelihood
// net like Table 1's netX learn when it is trained only through a Bayes update,
// post = multiply(prior, net(d) * 400), post.train(x), as a function of the prior's spread?
// The truth x is a random walk in [50, 350] cm, the net sees d = (x, 400 - x) / 100 (the two
// wall distances in metres), and the prior is NORMAL1D(x + offset, variance) — Table 1's x has
// a standard deviation of 3-7 cm. Prints the net's output (mean and standard deviation in cm)
// every 2000 steps: a net that has learnt nothing gives about 200 +- 115 (uniform on [0, 400]).
//   cmake --build build --target probe_likelihood_through_multiply
//   build/bench/experiments/probe_likelihood_through_multiply SD OFFSET_SD [STEPS]
//   e.g. SD OFFSET_SD = 7 5; 50 20; 140 40; 0 0
// SD 0 trains the net's output directly (net(d) * 400).train(x), the reference.
#include <ces/ces.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>

int main(int argc, char** argv) {
  if (argc < 3) return std::fprintf(stderr, "usage: %s SD OFFSET_SD [STEPS]\n", argv[0]), 2;
  const double sd = std::atof(argv[1]), offset_sd = std::atof(argv[2]);
  const int steps = argc > 3 ? std::atoi(argv[3]) : 10000;
  ces::set_training(true);
  ces::fa<std::vector<double>, ces::prob<double>> net(ces::twoLayerNeuronet, 2, 1, 5);
  std::mt19937_64 rng(3); // the truth's own stream, apart from the program's engine
  std::normal_distribution<double> n01;
  double x = 200;
  for (int s = 0; s <= steps; ++s) {
    x = std::clamp(x + 10 * n01(rng), 50.0, 350.0);
    const std::vector<double> d{x / 100, (400 - x) / 100};
    ces::prob<double> local = net.eval(d) * 400.0;
    if (s % 2000 == 0)
      std::printf("step %5d  truth %5.0f  net %5.0f +- %4.0f\n", s, x, double(local),
                  ces::stddev(local));
    if (sd <= 0) {
      local.train(x);
    } else {
      ces::prob<double> prior =
          ces::NORMAL1D(x + offset_sd * n01(rng), sd * sd); // NORMAL1D takes a variance
      ces::prob<double> post = ces::multiply(prior, local);
      post.train(x);
    }
  }
}
