// A linear map of the observation applied before the feature coder: y = M x.
//
// Tile coding resolves each coordinate on its own, so a quantity that lives on a diagonal of the
// observation (the catching state's x0 - x-1, the ball's motion in one frame) is best tiled
// after a change of coordinates that puts it on an axis.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

#include "splkeeper/learn/features.hpp"

namespace splkeeper::learn {

class ObservationTransform {
 public:
  // The identity on `dims` coordinates.
  explicit ObservationTransform(int dims = 0) : rows_(dims), cols_(dims) {}

  // y = M x with M given row-major (rows x cols); throws std::invalid_argument on a bad shape.
  ObservationTransform(std::vector<double> matrix, int rows, int cols)
      : rows_(rows), cols_(cols), matrix_(std::move(matrix)) {
    if (rows < 1 || cols < 1 || matrix_.size() != static_cast<std::size_t>(rows) * cols)
      detail::throw_invalid("transform matrix size", matrix_.size(), "rows x observation dimensions");
    for (double m : matrix_)
      if (!std::isfinite(m)) detail::throw_invalid("transform entry", m, "finite");
  }

  bool is_identity() const { return matrix_.empty(); }
  int input_dims() const { return cols_; }
  int output_dims() const { return rows_; }

  // Writes output_dims() values of y for input_dims() values of x.
  void apply(const double* x, double* y) const {
    if (matrix_.empty()) {
      for (int i = 0; i < cols_; ++i) y[i] = x[i];
      return;
    }
    const double* m = matrix_.data();
    for (int r = 0; r < rows_; ++r, m += cols_) {
      double sum = 0.0;
      for (int c = 0; c < cols_; ++c) sum += m[c] * x[c];
      y[r] = sum;
    }
  }

 private:
  int rows_;
  int cols_;
  std::vector<double> matrix_;
};

}  // namespace splkeeper::learn
