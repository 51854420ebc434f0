// The installed ces::datasets: a labelled CSV file written here is read back.
#include <ces/datasets.hpp>

#include <cstdio>
#include <fstream>
#include <string>

int main() {
  const std::string path = "datasets_program.csv";
  std::ofstream(path) << "0.5,1.5,go\n2,3,stop\n";
  const auto t = ces::datasets::read_labelled_csv(path, 2, {"go", "stop"});
  std::printf("%zu rows, last label %d\n", t.size(), t.labels.back());
  return t.size() == 2 && t.labels[1] == 1 && t.rows[0][1] == 1.5 ? 0 : 1;
}
