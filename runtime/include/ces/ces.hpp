// The CES runtime: everything a CES program (or a plain C++ program) needs.
//   prob<T> (prob.hpp), type-I operations (ops.hpp), multiply / truncate (multiply.hpp),
//   the problock engine (problock.hpp), the library of distributions (library.hpp),
//   observation (observe.hpp), printing (format.hpp), configuration and seeding (config.hpp).
// No Eigen here: the heavy numerics live in the compiled library.
#pragma once

#include <ces/config.hpp>
#include <ces/error.hpp>
#include <ces/fa.hpp>
#include <ces/format.hpp>
#include <ces/gaussian.hpp>
#include <ces/gaussian_mixture.hpp>
#include <ces/gaussian_nd.hpp>
#include <ces/library.hpp>
#include <ces/likelihood.hpp>
#include <ces/multiply.hpp>
#include <ces/observe.hpp>
#include <ces/ops.hpp>
#include <ces/pose.hpp>
#include <ces/prob.hpp>
#include <ces/problock.hpp>
#include <ces/program.hpp>
#include <ces/replay.hpp>
#include <ces/robot.hpp>
#include <ces/tracked.hpp>
#include <ces/train.hpp>
#include <ces/watch.hpp>
