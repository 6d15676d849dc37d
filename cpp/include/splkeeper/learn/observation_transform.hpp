// A linear map of the observation applied before the feature coder: y = M x.
//
// Tile coding resolves each coordinate on its own, so a quantity that lives on a diagonal of the
// observation (the catching state's x0 - x-1, the ball's motion in one frame) is best tiled
// after a change of coordinates that puts it on an axis.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <utility>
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

  // M row-major (output_dims x input_dims), empty for the identity.
  const std::vector<double>& matrix() const { return matrix_; }
  int input_dims() const { return cols_; }
  int output_dims() const { return rows_; }

  // Writes output_dims() values of y for input_dims() values of x.
  void apply(const double* x, double* y) const {
    if (matrix_.empty()) {
      std::copy_n(x, cols_, y);
      return;
    }
    const double* m = matrix_.data();
    for (int r = 0; r < rows_; ++r, m += cols_) y[r] = std::inner_product(m, m + cols_, x, 0.0);
  }

 private:
  int rows_;
  int cols_;
  std::vector<double> matrix_;
};

// Encodes float observations (optionally transformed) into sparse features in buffers made at
// construction, so encoding never allocates (the learners' agents and the robot-side runtime).
class ObservationEncoder {
 public:
  ObservationEncoder(FeatureCoder coder, ObservationTransform transform)
      : coder_(std::move(coder)),
        transform_(std::move(transform)),
        x_(static_cast<std::size_t>(transform_.input_dims())),
        y_(static_cast<std::size_t>(coder_.num_dims())),
        phi_(coder_.make_features()) {
    if (transform_.output_dims() != coder_.num_dims())
      detail::throw_invalid("transform rows", transform_.output_dims(), "the feature coder's dimensions");
  }

  const SparseFeatures& encode(const float* obs) const {
    std::copy_n(obs, x_.size(), x_.begin());
    transform_.apply(x_.data(), y_.data());
    coder_.encode(y_.data(), phi_);
    return phi_;
  }
  const FeatureCoder& coder() const { return coder_; }
  const ObservationTransform& transform() const { return transform_; }

 private:
  FeatureCoder coder_;
  ObservationTransform transform_;
  mutable std::vector<double> x_;
  mutable std::vector<double> y_;
  mutable SparseFeatures phi_;
};

}  // namespace splkeeper::learn
