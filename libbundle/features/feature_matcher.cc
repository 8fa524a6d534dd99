#include "libbundle/features/feature_matcher.h"
#include "libbundle/features/internal/descriptor_dots.h"
#include "libbundle/util/validation.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <tuple>
#include <utility>

#include <Eigen/Core>
#include <flann/flann.hpp>

namespace bundle {
namespace {

// Nearest neighbours of every row of `queries` among the rows of `data`:
// for each query, up to k (index, distance) pairs, nearest first. Distances
// are what the FLANN distance functor returns (squared for L2).
template <typename Distance>
void KnnSearch(const cv::Mat& data, const cv::Mat& queries, int k,
               const flann::IndexParams& params,
               std::vector<std::vector<size_t>>* indices,
               std::vector<std::vector<typename Distance::ResultType>>* dists) {
  using Element = typename Distance::ElementType;
  // FLANN takes non-const pointers but does not write through them.
  flann::Matrix<Element> dataset(const_cast<Element*>(data.ptr<Element>()),
                                 data.rows, data.cols);
  flann::Matrix<Element> query(const_cast<Element*>(queries.ptr<Element>()),
                               queries.rows, queries.cols);
  flann::Index<Distance> index(dataset, params);
  index.buildIndex();
  flann::SearchParams search(flann::FLANN_CHECKS_UNLIMITED, /*eps=*/0.0f,
                             /*sorted=*/true);
  search.cores = 1;
  index.knnSearch(query, *indices, *dists, std::min<int>(k, data.rows), search);
}

// Squared Euclidean distance by a plain sum, as FLANN's L2 computes it.
float SquaredDistance(const float* a, const float* b, int n) {
  float sum = 0.0f;
  for (int k = 0; k < n; ++k) {
    const float d = a[k] - b[k];
    sum += d * d;
  }
  return sum;
}

// Exact two nearest neighbours of every query row among the data rows
// (CV_32F, continuous) by brute force: |q - d|^2 = |q|^2 + |d|^2 - 2 q.d
// with the dot products as one matrix product per block of queries (about
// 6x faster than FLANN's exact kd-tree on 1024 x 128 SIFT descriptors,
// whose search in 128 dimensions visits nearly every leaf). The three best
// candidates by the product are re-ranked by the directly summed distance,
// so rounding in the product cannot change the answer beyond ties. Ties go
// to the lower data index.
void BruteForceTwoNearest(const cv::Mat& data, const cv::Mat& queries,
                          std::vector<int>* best, std::vector<float>* best_sq,
                          std::vector<float>* second_sq) {
  using RowMatrix =
      Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const int dim = data.cols;
  const int num_data = data.rows;
  const Eigen::Map<const RowMatrix> data_map(data.ptr<float>(), num_data, dim);
  const Eigen::VectorXf data_sq = data_map.rowwise().squaredNorm();
  constexpr int kBlock = 256;
  Eigen::MatrixXf dots;  // num_data x block, column per query
  for (int q0 = 0; q0 < queries.rows; q0 += kBlock) {
    const int nq = std::min(kBlock, queries.rows - q0);
    dots.resize(num_data, nq);
    internal::DescriptorDots(data.ptr<float>(), num_data,
                             queries.ptr<float>(q0), nq, dim, dots.data());
    for (int q = 0; q < nq; ++q) {
      // Three smallest of |d|^2 - 2 q.d (|q|^2 is common to the row).
      int cand[3] = {-1, -1, -1};
      float score[3] = {INFINITY, INFINITY, INFINITY};
      const float* column = dots.col(q).data();
      for (int d = 0; d < num_data; ++d) {
        const float value = data_sq[d] - 2.0f * column[d];
        if (!(value < score[2])) continue;
        int slot = 2;
        while (slot > 0 && value < score[slot - 1]) {
          score[slot] = score[slot - 1];
          cand[slot] = cand[slot - 1];
          --slot;
        }
        score[slot] = value;
        cand[slot] = d;
      }
      std::pair<float, int> exact[3];
      int num = 0;
      for (const int c : cand) {
        if (c < 0) continue;
        exact[num++] = {SquaredDistance(queries.ptr<float>(q0 + q),
                                        data.ptr<float>(c), dim),
                        c};
      }
      // Insertion sort of the <= 3 candidates, the order std::sort gives
      // (std::sort's inlined 16-element insertion pass made GCC 12 warn
      // -Warray-bounds on this 3-element array).
      for (int a = 1; a < num; ++a) {
        for (int b = a; b > 0 && exact[b] < exact[b - 1]; --b) {
          std::swap(exact[b], exact[b - 1]);
        }
      }
      const int row = q0 + q;
      if (num > 0) {
        (*best)[row] = exact[0].second;
        (*best_sq)[row] = exact[0].first;
      }
      if (num > 1) (*second_sq)[row] = exact[1].first;
    }
  }
}

struct Neighbours {
  // Per query: best index (or -1), best and second-best distance (true
  // metric: Euclidean or Hamming); second = +inf when there is none.
  std::vector<int> best;
  std::vector<float> best_distance;
  std::vector<float> second_distance;
};

Neighbours FindNeighbours(const cv::Mat& data, const cv::Mat& queries, int k,
                          const MatchingOptions& options) {
  Neighbours out;
  out.best.assign(queries.rows, -1);
  out.best_distance.assign(queries.rows, INFINITY);
  out.second_distance.assign(queries.rows, INFINITY);
  std::vector<std::vector<size_t>> indices;
  if (data.type() == CV_32F) {
    std::vector<float> best_sq(queries.rows, INFINITY);
    std::vector<float> second_sq(queries.rows, INFINITY);
    BruteForceTwoNearest(data, queries, &out.best, &best_sq, &second_sq);
    for (int q = 0; q < queries.rows; ++q) {
      if (out.best[q] >= 0) out.best_distance[q] = std::sqrt(best_sq[q]);
      if (k > 1 && std::isfinite(second_sq[q])) {
        out.second_distance[q] = std::sqrt(second_sq[q]);
      }
    }
  } else {
    std::vector<std::vector<unsigned int>> dists;
    if (options.hamming_index == HammingIndex::kLsh) {
      KnnSearch<flann::Hamming<unsigned char>>(
          data, queries, k,
          flann::LshIndexParams(options.lsh_table_number, options.lsh_key_size,
                                options.lsh_multi_probe_level),
          &indices, &dists);
    } else {
      KnnSearch<flann::Hamming<unsigned char>>(
          data, queries, k, flann::LinearIndexParams(), &indices, &dists);
    }
    for (int q = 0; q < queries.rows; ++q) {
      // LSH may find fewer than k neighbours; FLANN marks missing ones with
      // an index past the end.
      std::vector<std::pair<unsigned int, size_t>> found;
      for (size_t n = 0; n < indices[q].size(); ++n) {
        if (indices[q][n] < static_cast<size_t>(data.rows)) {
          found.emplace_back(dists[q][n], indices[q][n]);
        }
      }
      std::sort(found.begin(), found.end());
      if (!found.empty()) {
        out.best[q] = static_cast<int>(found[0].second);
        out.best_distance[q] = static_cast<float>(found[0].first);
      }
      if (found.size() > 1) {
        out.second_distance[q] = static_cast<float>(found[1].first);
      }
    }
  }
  return out;
}

}  // namespace

const char* HammingIndexName(HammingIndex index) {
  return EnumToName(kHammingIndexNames, index);
}

bool ParseHammingIndex(const std::string& name, HammingIndex* index) {
  return EnumFromName(kHammingIndexNames, name, index);
}

bool MatchingOptions::Validate(std::string* error) const {
  if (!(ratio > 0.0 && ratio <= 1.0)) {
    return ValidationError(error, "ratio", ratio, "must be in (0, 1]");
  }
  if (max_num_matches <= 0) {
    return ValidationError(error, "max_num_matches", max_num_matches,
                           "must be > 0");
  }
  if (lsh_table_number < 1) {
    return ValidationError(error, "lsh_table_number", lsh_table_number,
                           "must be >= 1");
  }
  if (lsh_key_size < 1 || lsh_key_size > 32) {
    return ValidationError(error, "lsh_key_size", lsh_key_size,
                           "must be in [1, 32]");
  }
  if (lsh_multi_probe_level < 0) {
    return ValidationError(error, "lsh_multi_probe_level",
                           lsh_multi_probe_level, "must be >= 0");
  }
  return true;
}

Status MatchDescriptors(const cv::Mat& descriptors_i,
                        const cv::Mat& descriptors_j,
                        const MatchingOptions& options,
                        std::vector<FeatureMatch>* matches) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument("matching." + error);
  matches->clear();
  if (descriptors_i.empty() || descriptors_j.empty()) return Status::Ok();
  if (descriptors_i.type() != descriptors_j.type() ||
      descriptors_i.cols != descriptors_j.cols ||
      (descriptors_i.type() != CV_32F && descriptors_i.type() != CV_8U)) {
    return InvalidArgument(
        "descriptors must both be CV_32F or both CV_8U with equal widths (got "
        "types " +
        std::to_string(descriptors_i.type()) + ", " +
        std::to_string(descriptors_j.type()) + " and widths " +
        std::to_string(descriptors_i.cols) + ", " +
        std::to_string(descriptors_j.cols) + ")");
  }
  const cv::Mat data_i =
      descriptors_i.isContinuous() ? descriptors_i : descriptors_i.clone();
  const cv::Mat data_j =
      descriptors_j.isContinuous() ? descriptors_j : descriptors_j.clone();
  const Neighbours forward = FindNeighbours(data_j, data_i, 2, options);
  Neighbours backward;
  if (options.mutual) backward = FindNeighbours(data_i, data_j, 1, options);

  for (int i = 0; i < data_i.rows; ++i) {
    const int j = forward.best[i];
    if (j < 0) continue;
    // The ratio test needs a second neighbour; without one it fails.
    if (!(forward.best_distance[i] <
          options.ratio * forward.second_distance[i])) {
      continue;
    }
    if (options.mutual && backward.best[j] != i) continue;
    matches->push_back({i, j, forward.best_distance[i]});
  }
  std::sort(matches->begin(), matches->end(),
            [](const FeatureMatch& a, const FeatureMatch& b) {
              return std::tie(a.distance, a.index_i, a.index_j) <
                     std::tie(b.distance, b.index_i, b.index_j);
            });
  if (static_cast<int>(matches->size()) > options.max_num_matches) {
    matches->resize(options.max_num_matches);
  }
  return Status::Ok();
}

Status MatchFrames(const Frame& frame_i, const Frame& frame_j,
                   const MatchingOptions& options,
                   std::vector<FeatureMatch>* matches) {
  return MatchDescriptors(frame_i.descriptors, frame_j.descriptors, options,
                          matches);
}

}  // namespace bundle
