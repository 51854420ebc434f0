// The training losses per net (docs/trace-format.md, "losses"): each .train() call in training
// mode adds its loss (-log q(target) for a distribution, q its kernel density or mass at the
// target; (v - target)^2 / 2 for a tracked double) to every net its gradient updates. A robot
// takes the sums each cycle for its trace. Reading never changes training.
// Light header: the learn layer writes these; higher layers only read them.
#pragma once

#include <string>
#include <vector>

namespace ces {

struct net_loss {
  std::string net; // the approximator's name (its key in the weights file)
  double loss = 0; // the sum over the calls
  long calls = 0;  // train() calls that updated the net since the last take
};
// The losses since the previous call, in the order of the nets' names; clears them.
std::vector<net_loss> take_training_losses();

namespace detail {
// The loss of the train() call whose gradient is being accumulated; the next
// apply_pending_gradients() adds it to every net the gradient touched.
void note_training_loss(double loss) noexcept;
// Called by apply_pending_gradients() for each net it updates.
void attribute_training_loss(const std::string& net);
// Called at the end of apply_pending_gradients(): the pending loss is used up.
void end_training_step() noexcept;
} // namespace detail

} // namespace ces
