// Sparse state features for linear action values: hashed tile coding and Gaussian RBFs.
//
// Both coders write into a SparseFeatures buffer of fixed capacity (max_active()), so encoding a
// state never allocates. FeatureCoder puts either coder behind one interface for the agents.
#pragma once

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace splkeeper::learn {

// Largest observation dimension the coders accept; their per-call scratch lives on the stack.
inline constexpr int kMaxFeatureDims = 32;
// Most offset tilings a TileCoder takes (2^12, so a power of two shifts by at most 12).
inline constexpr int kMaxTilings = 4096;

namespace detail {

// Throws std::invalid_argument("<name> = <value> must be <requirement>").
template <typename T>
[[noreturn]] inline void throw_invalid(const std::string& name, const T& value,
                                       const char* requirement) {
  std::ostringstream message;
  message << name << " = " << value << " must be " << requirement;
  throw std::invalid_argument(message.str());
}

// Indexed field name for messages, e.g. indexed("TileCoderConfig.low", 2) -> "...low[2]".
inline std::string indexed(const char* name, std::size_t i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}

// Checks the bounds of a coder's config: 1 to 32 dimensions, a per-dimension vector of as many
// entries, every low finite and every high finite and above its low.
inline void check_bounds(const std::string& config, const std::vector<double>& low, const std::vector<double>& high,
                         const char* per_dim, std::size_t per_dim_size) {
  const std::size_t dims = low.size();
  if (dims < 1 || dims > static_cast<std::size_t>(kMaxFeatureDims)) {
    throw_invalid(config + ".low.size()", dims, "in [1, 32]");
  }
  if (high.size() != dims) throw_invalid(config + ".high.size()", high.size(), "equal to low.size()");
  if (per_dim_size != dims) throw_invalid(config + "." + per_dim + ".size()", per_dim_size, "equal to low.size()");
  for (std::size_t d = 0; d < dims; ++d) {
    if (!std::isfinite(low[d])) throw_invalid(indexed((config + ".low").c_str(), d), low[d], "finite");
    if (!std::isfinite(high[d]) || !(high[d] > low[d])) {
      throw_invalid(indexed((config + ".high").c_str(), d), high[d], "finite and > low[d]");
    }
  }
}

// Clamps x to [low, high]; NaN goes to low, so a bad observation still yields valid indices.
inline double clip(double x, double low, double high) {
  if (!(x >= low)) return low;
  return x > high ? high : x;
}

}  // namespace detail

// The active features of one state: parallel arrays of indices and values, at most capacity().
class SparseFeatures {
 public:
  // Empty buffer with no capacity; give it one with reserve() or construct with a capacity.
  SparseFeatures() = default;
  // Buffer for up to `capacity` active features (use the coder's max_active()).
  explicit SparseFeatures(std::uint32_t capacity) { reserve(capacity); }

  // Allocates room for `capacity` features; the only call that allocates. Clears the contents.
  void reserve(std::uint32_t capacity) {
    index_.assign(capacity, 0);
    value_.assign(capacity, 0.0);
    clear();
  }

  // Removes all features (capacity kept).
  void clear() {
    size_ = 0;
    binary_ = true;
  }

  // Appends one feature; the caller guarantees size() < capacity().
  void push_back(std::uint32_t index, double value) {
    assert(size_ < index_.size());
    index_[size_] = index;
    value_[size_] = value;
    binary_ = binary_ && value == 1.0;
    ++size_;
  }

  // For coders: index storage to fill directly (capacity() entries), then set_binary_size().
  std::uint32_t* mutable_indices() { return index_.data(); }
  // For coders: the first n indices are filled and every value is 1.
  void set_binary_size(std::uint32_t n) {
    assert(n <= index_.size());
    std::fill(value_.begin(), value_.begin() + n, 1.0);
    size_ = n;
    binary_ = true;
  }

  // Active features now, and most the buffer holds.
  std::uint32_t size() const { return size_; }
  std::uint32_t capacity() const { return static_cast<std::uint32_t>(index_.size()); }
  // True when every active value is exactly 1 (tile coding); lets LinearQ skip multiplications.
  bool is_binary() const { return binary_; }

  // Feature indices and values of the active features (size() entries each, parallel).
  const std::uint32_t* indices() const { return index_.data(); }
  const double* values() const { return value_.data(); }

  // Sum of squared values; the step-size normaliser of SARSA (num_tilings for tile coding).
  double squared_norm() const {
    if (binary_) return static_cast<double>(size_);
    return std::inner_product(value_.begin(), value_.begin() + size_, value_.begin(), 0.0);
  }

 private:
  std::vector<std::uint32_t> index_;
  std::vector<double> value_;
  std::uint32_t size_ = 0;
  bool binary_ = true;
};

// Settings of a TileCoder; every per-dimension vector has one entry per observation dimension.
struct TileCoderConfig {
  // Lower bound of each observation dimension (observation units); smaller values clip to it.
  std::vector<double> low;
  // Upper bound of each observation dimension (observation units); larger values clip to it.
  std::vector<double> high;
  // Tiles across [low[d], high[d]] in one tiling (the resolution of dimension d).
  std::vector<int> tiles_per_dim;
  // Offset tilings = active features per state; a power of two >= 4 * dims spreads offsets best.
  int num_tilings = 8;
  // Entries of the hashed feature table; 0 = exact indexing, one feature per tile, no collisions.
  std::uint32_t memory_size = 0;
};

// Tile coding with asymmetric offsets (Sutton & Barto 2018, sec. 9.5.4; Sutton's tiles3).
//
// Tiling t is shifted by t * (1, 3, 5, 7, ...) * tile_width / num_tilings (taken modulo one tile
// width) along the dimensions. Coordinates are quantised to tile_width / num_tilings first, as in
// tiles3, so the offset arithmetic is exact integer arithmetic. A tiling covers every clipped
// state with tiles_per_dim[d] + 1 tiles per dimension (one extra for the offset). With a power
// of two num_tilings every odd displacement visits all num_tilings offsets, so along any axis the
// tilings' boundaries are evenly spaced 1 / num_tilings of a tile apart.
//
// Indexing. memory_size == 0: exact, feature = t * tiles_per_tiling + sum_d coord_d * stride_d
// (stride_0 = 1, stride_{d+1} = stride_d * (tiles_per_dim[d] + 1)), so num_features() =
// num_tilings * prod_d (tiles_per_dim[d] + 1) and distinct tiles never share a feature.
// memory_size > 0: the table is cut into num_tilings chunks of floor(memory_size / num_tilings)
// entries; tiling t maps its tile to fmix64(t * M_T + sum_d coord_d * M_d) (odd 64-bit
// multipliers M, murmur3's finaliser) reduced into chunk t by multiply-shift. Every state
// therefore activates exactly num_tilings DISTINCT features; a collision can only merge two tiles
// of the same tiling, and two given tiles do so with probability about 1 / chunk. Size the table
// so the tiles a task actually visits per tiling are well below the chunk size.
class TileCoder {
 public:
  // Validates the config; throws std::invalid_argument naming the bad field and value.
  explicit TileCoder(TileCoderConfig config) : config_(std::move(config)) {
    detail::check_bounds("TileCoderConfig", config_.low, config_.high, "tiles_per_dim", config_.tiles_per_dim.size());
    if (config_.num_tilings < 1 || config_.num_tilings > kMaxTilings) {
      detail::throw_invalid("TileCoderConfig.num_tilings", config_.num_tilings, "in [1, 4096]");
    }
    const std::size_t dims = config_.low.size();
    const auto n = static_cast<std::int64_t>(config_.num_tilings);
    dims_ = static_cast<int>(dims);
    num_tilings_ = config_.num_tilings;
    for (int shift = 0; shift < 13; ++shift) {
      if (num_tilings_ == (1 << shift)) tiling_shift_ = shift;
    }
    quant_scale_.resize(dims);
    max_quant_.resize(dims);
    multiplier_.resize(dims);
    double tiles_per_tiling = 1.0;
    std::uint64_t stride = 1;
    std::uint64_t seed = 0x5EEDC0DE1234ULL;
    tiling_multiplier_ = splitmix64(seed) | 1;
    for (std::size_t d = 0; d < dims; ++d) {
      const int tiles = config_.tiles_per_dim[d];
      // The quantised coordinate tiles * num_tilings must fit an int32.
      if (tiles < 1 || static_cast<std::int64_t>(tiles) * n > (std::int64_t{1} << 30)) {
        detail::throw_invalid(detail::indexed("TileCoderConfig.tiles_per_dim", d), tiles,
                              ">= 1 (and tiles_per_dim * num_tilings <= 2^30)");
      }
      tiles_per_tiling *= static_cast<double>(tiles) + 1.0;
      quant_scale_[d] = static_cast<double>(tiles) * static_cast<double>(num_tilings_) /
                        (config_.high[d] - config_.low[d]);
      // Bounds a few denormals apart would scale observations to infinity (found by fuzzing).
      if (!std::isfinite(quant_scale_[d]))
        detail::throw_invalid(detail::indexed("TileCoderConfig.high", d), config_.high[d],
                              "far enough above low for its tiles (the tile width underflows)");
      max_quant_[d] = tiles * num_tilings_;
      // Exact mode: mixed-radix strides (fit 32 bits there); hashed mode: odd random multipliers.
      multiplier_[d] = config_.memory_size == 0 ? stride : (splitmix64(seed) | 1);
      stride *= static_cast<std::uint64_t>(tiles + 1);
    }
    if (config_.memory_size == 0) {
      if (tiles_per_tiling * static_cast<double>(n) > static_cast<double>(kMaxExactFeatures)) {
        detail::throw_invalid("TileCoderConfig.memory_size", config_.memory_size,
                              "> 0 (hashed) here: exact indexing would need more than 2^26 features");
      }
      chunk_ = static_cast<std::uint32_t>(stride);
      num_features_ = chunk_ * static_cast<std::uint32_t>(num_tilings_);
    } else if (config_.memory_size < static_cast<std::uint32_t>(config_.num_tilings)) {
      detail::throw_invalid("TileCoderConfig.memory_size", config_.memory_size, "0 (exact) or >= num_tilings");
    } else {
      chunk_ = config_.memory_size / static_cast<std::uint32_t>(num_tilings_);
      num_features_ = config_.memory_size;
    }
    // Offset of tiling t along dimension d in units of tile_width / num_tilings: t * (2d + 1).
    offset_.resize(static_cast<std::size_t>(num_tilings_) * dims);
    for (int d = 0; d < dims_; ++d) {
      for (int t = 0; t < num_tilings_; ++t) {
        offset_[static_cast<std::size_t>(d) * num_tilings_ + static_cast<std::size_t>(t)] =
            static_cast<std::int32_t>((static_cast<std::int64_t>(t) * (2 * d + 1)) % n);
      }
    }
  }

  // Writes the num_tilings active features of state x (num_dims() values, float or double, as
  // the tasks write float observations), all with value 1.
  template <typename Real>
  void encode(const Real* x, SparseFeatures& out) const {
    static_assert(std::is_floating_point_v<Real>, "observations are float or double");
    assert(out.capacity() >= max_active());
    const std::int32_t n = num_tilings_;
    // Dimension by dimension, every tiling at once: tiling t's coordinate along d is the tile of
    // the quantised position base * n + rest shifted by offset[d][t], i.e. base + 1 exactly when
    // offset[d][t] >= n - rest. key[t] accumulates sum_d coord_d * multiplier_d.
    constexpr std::int32_t kBlock = 64;
    std::uint64_t key[kBlock];
    std::uint64_t base_key = 0;
    std::int32_t carry_from[kMaxFeatureDims];
    for (int d = 0; d < dims_; ++d) {
      const double xd = detail::clip(static_cast<double>(x[d]), config_.low[d], config_.high[d]);
      const std::int32_t q = std::min(
          static_cast<std::int32_t>((xd - config_.low[d]) * quant_scale_[d]), max_quant_[d]);
      const std::int32_t base = tiling_shift_ >= 0 ? q >> tiling_shift_ : q / n;
      carry_from[d] = n - (q - base * n);
      base_key += static_cast<std::uint64_t>(base) * multiplier_[d];
    }
    std::uint32_t* index = out.mutable_indices();
    for (std::int32_t first = 0; first < n; first += kBlock) {
      const std::int32_t count = std::min(kBlock, n - first);
      for (std::int32_t k = 0; k < count; ++k) key[k] = base_key;
      for (int d = 0; d < dims_; ++d) {
        const std::int32_t* offset = offset_.data() + static_cast<std::size_t>(d) * n + first;
        const std::uint64_t step = multiplier_[d];
        const std::int32_t from = carry_from[d];
        // Branch-free select: the carry pattern changes with every state, so a branch mispredicts.
        for (std::int32_t k = 0; k < count; ++k) {
          key[k] += step & (std::uint64_t{0} - static_cast<std::uint64_t>(offset[k] >= from));
        }
      }
      for (std::int32_t k = 0; k < count; ++k) index[first + k] = feature(first + k, key[k]);
    }
    out.set_binary_size(static_cast<std::uint32_t>(n));
  }

  // Feature index of the tile with integer coordinates coords (num_dims() entries) in tiling t;
  // coords[d] in [0, tiles_per_dim[d]]. The mapping encode() uses, exposed for tests and tools.
  std::uint32_t index_of(int tiling, const std::int32_t* coords) const {
    std::uint64_t key = 0;
    for (int d = 0; d < dims_; ++d) key += static_cast<std::uint64_t>(coords[d]) * multiplier_[d];
    return feature(tiling, key);
  }

  // Size of the feature space (weights per action).
  std::uint32_t num_features() const { return num_features_; }
  // Active features per state: exactly num_tilings.
  std::uint32_t max_active() const { return static_cast<std::uint32_t>(num_tilings_); }
  int num_dims() const { return dims_; }
  int num_tilings() const { return num_tilings_; }
  const TileCoderConfig& config() const { return config_; }

 private:
  // Cap on exact feature tables (64 Mi features), beyond which hashing is required.
  static constexpr std::uint64_t kMaxExactFeatures = std::uint64_t{1} << 26;

  static std::uint64_t splitmix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

  // Feature of tiling t's tile with key sum_d coord_d * multiplier_d (see the class comment).
  std::uint32_t feature(int tiling, std::uint64_t key) const {
    const auto t = static_cast<std::uint32_t>(tiling);
    if (config_.memory_size == 0) return t * chunk_ + static_cast<std::uint32_t>(key);
    std::uint64_t h = key + static_cast<std::uint64_t>(t) * tiling_multiplier_;
    h ^= h >> 33;
    h *= 0xFF51AFD7ED558CCDULL;
    h ^= h >> 33;
    h *= 0xC4CEB9FE1A85EC53ULL;
    h ^= h >> 33;
    return t * chunk_ + static_cast<std::uint32_t>(((h >> 32) * chunk_) >> 32);
  }

  TileCoderConfig config_;
  int dims_ = 0;
  int num_tilings_ = 0;
  int tiling_shift_ = -1;                // log2(num_tilings) when a power of two, else -1
  std::vector<double> quant_scale_;      // quantisation steps per observation unit, per dimension
  std::vector<std::int32_t> max_quant_;  // largest quantised coordinate (the upper bound)
  std::vector<std::uint64_t> multiplier_;  // per-dimension key weights (strides or hash odds)
  std::uint64_t tiling_multiplier_ = 1;    // hash weight of the tiling number
  std::vector<std::int32_t> offset_;     // (dims x num_tilings) offsets, units of width/tilings
  std::uint32_t chunk_ = 0;              // features reserved for each tiling
  std::uint32_t num_features_ = 0;
};

// Settings of RbfFeatures; every per-dimension vector has one entry per observation dimension.
struct RbfConfig {
  // Lower bound of each observation dimension (observation units); the first centre sits here.
  std::vector<double> low;
  // Upper bound of each observation dimension (observation units); the last centre sits here.
  std::vector<double> high;
  // Centres along dimension d, evenly spaced over [low, high] (1 = one centre in the middle).
  std::vector<int> centres_per_dim;
  // sigma_d = width_factor * centre spacing_d (spacing_d = high - low for a single centre).
  double width_factor = 1.0;
  // Centres farther than cutoff_sigmas * sigma_d in any dimension are not emitted (box cutoff).
  double cutoff_sigmas = 3.0;
  // Divide the emitted values by their sum so they add up to 1 (a normalised RBF network).
  bool normalize = false;
};

// Gaussian radial basis functions on a regular grid of centres, kept sparse by a cutoff.
//
// phi_j(x) = prod_d exp(-0.5 * ((x_d - c_{j,d}) / sigma_d)^2) for the centres j whose every
// coordinate lies within cutoff_sigmas * sigma_d of x_d (x clipped to [low, high]); feature index
// j = sum_d k_d * stride_d with grid index k_d along dimension d and stride_0 = 1.
class RbfFeatures {
 public:
  // Validates the config; throws std::invalid_argument naming the bad field and value.
  explicit RbfFeatures(RbfConfig config) : config_(std::move(config)) {
    detail::check_bounds("RbfConfig", config_.low, config_.high, "centres_per_dim", config_.centres_per_dim.size());
    const std::size_t dims = config_.low.size();
    if (!std::isfinite(config_.width_factor) || !(config_.width_factor > 0.0)) {
      detail::throw_invalid("RbfConfig.width_factor", config_.width_factor, "finite and > 0");
    }
    // Below half a spacing some states would fall between the windows of two centres.
    if (!std::isfinite(config_.cutoff_sigmas) ||
        !(config_.cutoff_sigmas * config_.width_factor >= 0.5)) {
      detail::throw_invalid("RbfConfig.cutoff_sigmas", config_.cutoff_sigmas,
                            "finite with cutoff_sigmas * width_factor >= 0.5 (every state must "
                            "reach a centre)");
    }
    dims_ = static_cast<int>(dims);
    spacing_.resize(dims);
    sigma_.resize(dims);
    stride_.resize(dims);
    window_offset_.resize(dims);
    window_.resize(dims);
    reach_ = config_.cutoff_sigmas * config_.width_factor;  // in spacings
    double num_features = 1.0;
    double max_active = 1.0;
    std::uint32_t window_total = 0;
    std::uint32_t stride = 1;
    for (std::size_t d = 0; d < dims; ++d) {
      const int centres = config_.centres_per_dim[d];
      if (centres < 1 || centres > (1 << 24)) {
        detail::throw_invalid(detail::indexed("RbfConfig.centres_per_dim", d), centres,
                              "in [1, 2^24]");
      }
      const double range = config_.high[d] - config_.low[d];
      spacing_[d] = centres > 1 ? range / (centres - 1) : range;
      sigma_[d] = config_.width_factor * spacing_[d];
      // Most integers in a closed interval of length 2 * reach.
      const double window = std::min<double>(centres, std::floor(2.0 * reach_) + 1.0);
      window_[d] = static_cast<std::int32_t>(window);
      window_offset_[d] = window_total;
      window_total += static_cast<std::uint32_t>(window);
      if (window_total > kMaxWindowTotal) {
        detail::throw_invalid("RbfConfig.cutoff_sigmas", config_.cutoff_sigmas,
                              "small enough that at most 1024 centres per state lie within the "
                              "cutoff, summed over dimensions");
      }
      num_features *= centres;
      max_active *= window;
      stride_[d] = stride;
      stride *= static_cast<std::uint32_t>(std::min<double>(centres, 4294967295.0));
    }
    if (num_features > 4294967295.0) {
      detail::throw_invalid("RbfConfig.centres_per_dim (product)", num_features, "< 2^32");
    }
    if (max_active > static_cast<double>(kMaxActive)) {
      detail::throw_invalid("RbfConfig.cutoff_sigmas", config_.cutoff_sigmas,
                            "small enough that at most 2^20 centres are active per state");
    }
    num_features_ = static_cast<std::uint32_t>(num_features);
    max_active_ = static_cast<std::uint32_t>(max_active);
  }

  // Writes the centres within the cutoff of state x (num_dims() float or double values) and
  // their activations.
  template <typename Real>
  void encode(const Real* x, SparseFeatures& out) const {
    static_assert(std::is_floating_point_v<Real>, "observations are float or double");
    assert(out.capacity() >= max_active());
    double gauss[kMaxWindowTotal];  // 1-D activations of each dimension's window, concatenated
    std::int32_t first[kMaxFeatureDims];
    std::int32_t count[kMaxFeatureDims];
    double norm = 1.0;
    for (int d = 0; d < dims_; ++d) {
      const double xd = detail::clip(static_cast<double>(x[d]), config_.low[d], config_.high[d]);
      const int centres = config_.centres_per_dim[d];
      double* g = gauss + window_offset_[d];
      // In spacings from the first centre; a single centre (in the middle) is always within reach.
      const double pos = centres > 1 ? (xd - config_.low[d]) / spacing_[d] : 0.0;
      const auto lo = static_cast<std::int32_t>(std::max(0.0, std::ceil(pos - reach_)));
      // Capping at the window size guards against rounding at both interval ends at once.
      const auto hi = static_cast<std::int32_t>(std::min(
          {static_cast<double>(centres - 1), std::floor(pos + reach_), static_cast<double>(lo + window_[d] - 1)}));
      first[d] = lo;
      count[d] = hi - lo + 1;
      for (std::int32_t k = 0; k < count[d]; ++k) {
        const double z = (xd - centre(d, lo + k)) / sigma_[d];
        g[k] = std::exp(-0.5 * z * z);
      }
      if (config_.normalize) {
        // The product kernel is separable, so the sum over the box is the product of 1-D sums.
        norm *= std::accumulate(g, g + count[d], 0.0);
      }
    }
    out.clear();
    const double scale = config_.normalize ? 1.0 / norm : 1.0;
    // Odometer over the box of windows; prefix_* hold the partial products of dimensions < d.
    std::int32_t k[kMaxFeatureDims] = {};
    double prefix_value[kMaxFeatureDims + 1];
    std::uint32_t prefix_index[kMaxFeatureDims + 1];
    prefix_value[0] = scale;
    prefix_index[0] = 0;
    int d = 0;
    for (;;) {
      for (; d < dims_; ++d) {
        prefix_value[d + 1] = prefix_value[d] * gauss[window_offset_[d] + k[d]];
        prefix_index[d + 1] =
            prefix_index[d] + static_cast<std::uint32_t>(first[d] + k[d]) * stride_[d];
      }
      out.push_back(prefix_index[dims_], prefix_value[dims_]);
      // Advance the last dimension fastest; carry into earlier ones, rebuild prefixes from d.
      d = dims_ - 1;
      while (d >= 0 && ++k[d] == count[d]) {
        k[d] = 0;
        --d;
      }
      if (d < 0) break;
    }
  }

  // Size of the feature space (number of centres).
  std::uint32_t num_features() const { return num_features_; }
  // Most centres any state activates (the product of the per-dimension window sizes).
  std::uint32_t max_active() const { return max_active_; }
  int num_dims() const { return dims_; }
  // Coordinate of grid centre k along dimension d (observation units).
  double centre(int d, int k) const {
    return config_.centres_per_dim[d] == 1 ? 0.5 * (config_.low[d] + config_.high[d])
                                           : config_.low[d] + k * spacing_[d];
  }
  // Width of the Gaussians along dimension d (observation units).
  double sigma(int d) const { return sigma_[d]; }
  const RbfConfig& config() const { return config_; }

 private:
  static constexpr std::uint32_t kMaxWindowTotal = 1024;
  static constexpr std::uint32_t kMaxActive = std::uint32_t{1} << 20;

  RbfConfig config_;
  int dims_ = 0;
  std::vector<double> spacing_;               // distance between neighbouring centres
  std::vector<double> sigma_;                 // Gaussian width per dimension
  double reach_ = 0.0;                        // cutoff radius in spacings (every dimension)
  std::vector<std::uint32_t> stride_;         // mixed-radix strides of the centre index
  std::vector<std::uint32_t> window_offset_;  // where each dimension's window starts in scratch
  std::vector<std::int32_t> window_;          // most centres within the cutoff, per dimension
  std::uint32_t num_features_ = 0;
  std::uint32_t max_active_ = 0;
};

// Either coder behind one interface, so agents and trainers take features without templates.
class FeatureCoder {
 public:
  FeatureCoder(TileCoder coder) : coder_(std::move(coder)) {}  // NOLINT: implicit by design
  FeatureCoder(RbfFeatures coder) : coder_(std::move(coder)) {}  // NOLINT: implicit by design

  // Writes the active features of state x (num_dims() float or double values) into out.
  template <typename Real>
  void encode(const Real* x, SparseFeatures& out) const {
    std::visit([&](const auto& coder) { coder.encode(x, out); }, coder_);
  }

  // A buffer large enough for any state; allocate once, reuse every step.
  SparseFeatures make_features() const { return SparseFeatures(max_active()); }

  // The wrapped coder's num_features(), max_active() and num_dims().
  std::uint32_t num_features() const {
    return std::visit([](const auto& c) { return c.num_features(); }, coder_);
  }
  std::uint32_t max_active() const {
    return std::visit([](const auto& c) { return c.max_active(); }, coder_);
  }
  int num_dims() const {
    return std::visit([](const auto& c) { return c.num_dims(); }, coder_);
  }
  // The tile coder or the RBF coder, nullptr for the other kind.
  const TileCoder* tile_coder() const { return std::get_if<TileCoder>(&coder_); }
  const RbfFeatures* rbf() const { return std::get_if<RbfFeatures>(&coder_); }

 private:
  std::variant<TileCoder, RbfFeatures> coder_;
};

}  // namespace splkeeper::learn
