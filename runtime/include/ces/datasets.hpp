// ces::datasets — labelled sensor data recorded by real robots, read into plain tables for
// training approximators on (the paper's "hand-labelled data" workflow), and the predictions a
// program makes on such data written out for whoever scores them.
//
//   auto t = ces::datasets::read_labelled_csv("sensor_readings_24.csv.gz", 24,
//                                             {"Move-Forward", "Sharp-Right-Turn", ...});
//   t.rows[i]   // 24 numbers, as in the file
//   t.labels[i] // index into the class list given
//
// The reader is strict: every line must hold exactly `features` numbers and one of the given
// class names, comma-separated; anything else is a ces::error "FILE:LINE: what is wrong", and
// nothing of a refused file is returned. A file is read as gzip when it starts with gzip's magic
// bytes and as plain text otherwise (zlib decides, by content, not by name). The library is its
// own target, ces::datasets (runtime/src/datasets/), so programs that read no data files do not
// link zlib.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace ces::datasets {

// Rows of equal length with a class each, in file order.
struct labelled_table {
  std::vector<std::string> classes;      // the class names given to the reader; label = index
  std::vector<std::vector<double>> rows; // rows[i].size() == features for every i
  std::vector<int> labels;               // labels[i] in [0, classes.size())
  std::vector<long> lines;               // the file line each row came from (1-based)
  std::size_t size() const { return rows.size(); }
};

// Reads `path`: one row a line, `features` finite numbers and then a class name from `classes`,
// separated by commas (spaces around a field are allowed; a final newline is optional; "\r\n"
// line ends are accepted). Refused with a ces::error naming the file and the line: a wrong
// column count, a field that is not a finite number, an unknown class name, an empty line. Also
// refused: a file that cannot be opened or decompressed, one without rows, `features` 0, an empty
// or repeated class name in `classes`.
labelled_table read_labelled_csv(const std::string& path, std::size_t features,
                                 const std::vector<std::string>& classes);

// A classifier's output on a table, for scoring outside the program.
struct predictions {
  std::vector<std::string> classes;
  std::vector<int> labels;                        // the true class of each row
  std::vector<std::vector<double>> probabilities; // per row, one probability per class
  double train_s = 0.0;                           // wall-clock seconds spent training
  double predict_us = 0.0;                        // wall-clock microseconds per prediction
};

// Writes `p` as one JSON object {"classes", "labels", "probabilities", "train_s", "predict_us"},
// atomically (a reader sees the previous file or the complete new one). Refused before anything
// is written: rows of probabilities whose count differs from the labels', a row without one
// probability per class, a probability that is not finite in [0, 1], a label out of range.
void save_predictions(const std::string& path, const predictions& p);

} // namespace ces::datasets
