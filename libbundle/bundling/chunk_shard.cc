#include "libbundle/bundling/chunk_shard.h"

#include <cstring>
#include <utility>

#include "libbundle/util/byte_io.h"
#include "libbundle/util/file_util.h"

namespace bundle {
namespace {

constexpr char kMagic[8] = {'B', 'N', 'D', 'L', 'C', 'H', 'N', 'K'};
constexpr char kEnd[4] = {'E', 'N', 'D', '.'};

// Writers and readers of each value type, in the same order. A reader's
// `what` names the field in errors.

void Put(ByteWriter* w, const Pose3d& pose) {
  double p[7];
  pose.ToParameters(p);
  for (double v : p) w->F64(v);
}
Status Get(ByteReader* r, const std::string& what, Pose3d* pose) {
  double p[7];
  for (double& v : p) BUNDLE_RETURN_IF_ERROR(r->F64(what, &v));
  *pose = Pose3d::FromParameters(p);
  return Status::Ok();
}

void Put(ByteWriter* w, const std::optional<Pose3d>& pose) {
  w->Le<uint8_t>(pose ? 1 : 0);
  if (pose) Put(w, *pose);
}
Status Get(ByteReader* r, const std::string& what,
           std::optional<Pose3d>* pose) {
  uint8_t has = 0;
  BUNDLE_RETURN_IF_ERROR(r->Le(what, &has));
  if (has > 1) return r->Error(what + ": flag " + std::to_string(has));
  pose->reset();
  if (has == 0) return Status::Ok();
  Pose3d value;
  BUNDLE_RETURN_IF_ERROR(Get(r, what, &value));
  *pose = value;
  return Status::Ok();
}

void Put(ByteWriter* w, const Vector3d& v) {
  for (int k = 0; k < 3; ++k) w->F64(v[k]);
}
Status Get(ByteReader* r, const std::string& what, Vector3d* v) {
  for (int k = 0; k < 3; ++k) BUNDLE_RETURN_IF_ERROR(r->F64(what, &(*v)[k]));
  return Status::Ok();
}

// Integers as int32; readers reject what does not fit.
Status GetInt(ByteReader* r, const std::string& what, int* value) {
  int32_t v = 0;
  BUNDLE_RETURN_IF_ERROR(r->Le(what, &v));
  *value = v;
  return Status::Ok();
}

// A vector: uint64 count, then the items; `min_size` bytes per item bound
// the count before anything is allocated.
template <typename T, typename PutItem>
void PutVector(ByteWriter* w, const std::vector<T>& items, PutItem put) {
  w->Le<uint64_t>(items.size());
  for (const T& item : items) put(w, item);
}
template <typename T, typename GetItem>
Status GetVector(ByteReader* r, const std::string& what, size_t min_size,
                 std::vector<T>* items, GetItem get) {
  uint64_t count = 0;
  BUNDLE_RETURN_IF_ERROR(r->Le(what + " count", &count));
  BUNDLE_RETURN_IF_ERROR(r->Count(what, count, min_size));
  items->clear();
  items->resize(count);
  for (uint64_t k = 0; k < count; ++k) {
    BUNDLE_RETURN_IF_ERROR(
        get(r, what + " " + std::to_string(k), &(*items)[k]));
  }
  return Status::Ok();
}

void PutFloats(ByteWriter* w, const std::vector<float>& v) {
  PutVector(w, v, [](ByteWriter* w, float x) { w->F32(x); });
}
Status GetFloats(ByteReader* r, const std::string& what,
                 std::vector<float>* v) {
  return GetVector(r, what, 4, v,
                   [](ByteReader* r, const std::string& what, float* x) {
                     return r->F32(what, x);
                   });
}

void Put(ByteWriter* w, const CameraIntrinsics& c) {
  w->String(c.name);
  w->Le<int32_t>(c.width);
  w->Le<int32_t>(c.height);
  for (double v : {c.fx, c.fy, c.cx, c.cy, c.k1, c.k2, c.p1, c.p2, c.k3}) {
    w->F64(v);
  }
}
Status Get(ByteReader* r, const std::string& what, CameraIntrinsics* c) {
  BUNDLE_RETURN_IF_ERROR(r->String(what + " name", &c->name));
  BUNDLE_RETURN_IF_ERROR(GetInt(r, what + " width", &c->width));
  BUNDLE_RETURN_IF_ERROR(GetInt(r, what + " height", &c->height));
  for (double* v : {&c->fx, &c->fy, &c->cx, &c->cy, &c->k1, &c->k2, &c->p1,
                    &c->p2, &c->k3}) {
    BUNDLE_RETURN_IF_ERROR(r->F64(what, v));
  }
  return Status::Ok();
}

void Put(ByteWriter* w, const DenseFrame& f) {
  Put(w, f.camera);
  w->Le<int32_t>(f.width);
  w->Le<int32_t>(f.height);
  PutFloats(w, f.depth);
  PutVector(w, f.normals, [](ByteWriter* w, const Vector3f& n) {
    for (int k = 0; k < 3; ++k) w->F32(n[k]);
  });
  PutFloats(w, f.intensity);
  PutFloats(w, f.gradient_u);
  PutFloats(w, f.gradient_v);
}
Status Get(ByteReader* r, const std::string& what, DenseFrame* f) {
  BUNDLE_RETURN_IF_ERROR(Get(r, what + " camera", &f->camera));
  BUNDLE_RETURN_IF_ERROR(GetInt(r, what + " width", &f->width));
  BUNDLE_RETURN_IF_ERROR(GetInt(r, what + " height", &f->height));
  BUNDLE_RETURN_IF_ERROR(GetFloats(r, what + " depth", &f->depth));
  BUNDLE_RETURN_IF_ERROR(
      GetVector(r, what + " normals", 12, &f->normals,
                [](ByteReader* r, const std::string& what, Vector3f* n) {
                  for (int k = 0; k < 3; ++k) {
                    BUNDLE_RETURN_IF_ERROR(r->F32(what, &(*n)[k]));
                  }
                  return Status::Ok();
                }));
  BUNDLE_RETURN_IF_ERROR(GetFloats(r, what + " intensity", &f->intensity));
  BUNDLE_RETURN_IF_ERROR(GetFloats(r, what + " gradient_u", &f->gradient_u));
  BUNDLE_RETURN_IF_ERROR(GetFloats(r, what + " gradient_v", &f->gradient_v));
  const size_t n = static_cast<size_t>(f->width) * f->height;
  if (f->width < 0 || f->height < 0 || f->depth.size() != n ||
      (!f->normals.empty() && f->normals.size() != n)) {
    return r->Error(what + ": " + std::to_string(f->depth.size()) +
                    " depth values for " + std::to_string(f->width) + "x" +
                    std::to_string(f->height) + " pixels");
  }
  return Status::Ok();
}

void Put(ByteWriter* w, const Keypoint& k) {
  w->F32(k.pixel.x());
  w->F32(k.pixel.y());
  w->F32(k.size);
  w->F32(k.angle);
  w->F32(k.response);
  w->Le<int32_t>(k.octave);
  Put(w, k.point_in_cam);
}
Status Get(ByteReader* r, const std::string& what, Keypoint* k) {
  for (float* v :
       {&k->pixel.x(), &k->pixel.y(), &k->size, &k->angle, &k->response}) {
    BUNDLE_RETURN_IF_ERROR(r->F32(what, v));
  }
  BUNDLE_RETURN_IF_ERROR(GetInt(r, what + " octave", &k->octave));
  return Get(r, what, &k->point_in_cam);
}

void Put(ByteWriter* w, const cv::Mat& m) {
  w->Le<int32_t>(m.rows);
  w->Le<int32_t>(m.cols);
  w->Le<int32_t>(m.type());
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  const size_t bytes = c.total() * c.elemSize();
  w->Le<uint64_t>(bytes);
  if (bytes > 0) w->Bytes(c.data, bytes);
}
Status Get(ByteReader* r, const std::string& what, cv::Mat* m) {
  int rows = 0, cols = 0, type = 0;
  BUNDLE_RETURN_IF_ERROR(GetInt(r, what + " rows", &rows));
  BUNDLE_RETURN_IF_ERROR(GetInt(r, what + " cols", &cols));
  BUNDLE_RETURN_IF_ERROR(GetInt(r, what + " type", &type));
  uint64_t bytes = 0;
  BUNDLE_RETURN_IF_ERROR(r->Le(what + " size", &bytes));
  if (rows == 0 && cols == 0 && bytes == 0) {
    *m = cv::Mat();
    return Status::Ok();
  }
  if (rows <= 0 || cols <= 0 || (type != CV_32F && type != CV_8U)) {
    return r->Error(what + ": " + std::to_string(rows) + "x" +
                    std::to_string(cols) + " of type " + std::to_string(type) +
                    " is no descriptor matrix");
  }
  const uint64_t expected =
      static_cast<uint64_t>(rows) * cols * (type == CV_32F ? 4 : 1);
  if (bytes != expected) {
    return r->Error(what + ": " + std::to_string(bytes) + " bytes for " +
                    std::to_string(rows) + "x" + std::to_string(cols));
  }
  std::string data;
  BUNDLE_RETURN_IF_ERROR(r->Bytes(what, bytes, &data));
  m->create(rows, cols, type);
  std::memcpy(m->data, data.data(), bytes);
  return Status::Ok();
}

void Put(ByteWriter* w, const Frame& f) {
  w->Le<int32_t>(f.id);
  w->F64(f.timestamp);
  w->F64(f.depth_timestamp);
  Put(w, f.camera);
  Put(w, f.world_from_cam_gt);
  PutVector(w, f.keypoints,
            [](ByteWriter* w, const Keypoint& k) { Put(w, k); });
  Put(w, f.descriptors);
  Put(w, f.dense);
}
Status Get(ByteReader* r, const std::string& what, Frame* f) {
  BUNDLE_RETURN_IF_ERROR(GetInt(r, what + " id", &f->id));
  BUNDLE_RETURN_IF_ERROR(r->F64(what + " timestamp", &f->timestamp));
  BUNDLE_RETURN_IF_ERROR(
      r->F64(what + " depth timestamp", &f->depth_timestamp));
  BUNDLE_RETURN_IF_ERROR(Get(r, what + " camera", &f->camera));
  BUNDLE_RETURN_IF_ERROR(Get(r, what + " ground truth", &f->world_from_cam_gt));
  BUNDLE_RETURN_IF_ERROR(
      GetVector(r, what + " keypoint", 48, &f->keypoints,
                [](ByteReader* r, const std::string& what, Keypoint* k) {
                  return Get(r, what, k);
                }));
  BUNDLE_RETURN_IF_ERROR(Get(r, what + " descriptors", &f->descriptors));
  if (f->descriptors.rows != static_cast<int>(f->keypoints.size())) {
    return r->Error(what + ": " + std::to_string(f->descriptors.rows) +
                    " descriptors for " + std::to_string(f->keypoints.size()) +
                    " keypoints");
  }
  return Get(r, what + " dense cache", &f->dense);
}

void Put(ByteWriter* w, const SolverSummary& s) {
  w->String(s.solver);
  w->Le<uint32_t>(static_cast<uint32_t>(s.termination));
  w->String(s.message);
  w->Le<int32_t>(s.iterations);
  w->F64(s.initial_cost);
  w->F64(s.final_cost);
  w->Le<int32_t>(s.num_non_finite_steps);
  w->Le<int32_t>(s.total_linear_iterations);
  w->F64(s.total_time_s);
  PutVector(w, s.per_iteration, [](ByteWriter* w, const IterationSummary& i) {
    w->Le<int32_t>(i.iteration);
    for (double v : {i.cost, i.gradient_max_norm, i.step_norm}) w->F64(v);
    w->Le<uint8_t>((i.step_accepted ? 1 : 0) | (i.step_non_finite ? 2 : 0));
    w->Le<int32_t>(i.linear_iterations);
    for (double v : {i.lambda, i.time_s, i.cumulative_time_s}) w->F64(v);
  });
}
Status Get(ByteReader* r, const std::string& what, SolverSummary* s) {
  BUNDLE_RETURN_IF_ERROR(r->String(what + " solver", &s->solver));
  uint32_t termination = 0;
  BUNDLE_RETURN_IF_ERROR(r->Le(what + " termination", &termination));
  if (termination > static_cast<uint32_t>(TerminationType::kFailure)) {
    return r->Error(what + ": termination " + std::to_string(termination));
  }
  s->termination = static_cast<TerminationType>(termination);
  BUNDLE_RETURN_IF_ERROR(r->String(what + " message", &s->message));
  BUNDLE_RETURN_IF_ERROR(GetInt(r, what + " iterations", &s->iterations));
  BUNDLE_RETURN_IF_ERROR(r->F64(what, &s->initial_cost));
  BUNDLE_RETURN_IF_ERROR(r->F64(what, &s->final_cost));
  BUNDLE_RETURN_IF_ERROR(GetInt(r, what, &s->num_non_finite_steps));
  BUNDLE_RETURN_IF_ERROR(GetInt(r, what, &s->total_linear_iterations));
  BUNDLE_RETURN_IF_ERROR(r->F64(what, &s->total_time_s));
  return GetVector(
      r, what + " iteration", 61, &s->per_iteration,
      [](ByteReader* r, const std::string& what, IterationSummary* i) {
        BUNDLE_RETURN_IF_ERROR(GetInt(r, what, &i->iteration));
        for (double* v : {&i->cost, &i->gradient_max_norm, &i->step_norm}) {
          BUNDLE_RETURN_IF_ERROR(r->F64(what, v));
        }
        uint8_t flags = 0;
        BUNDLE_RETURN_IF_ERROR(r->Le(what, &flags));
        if (flags > 3) {
          return r->Error(what + ": step flags " + std::to_string(flags));
        }
        i->step_accepted = flags & 1;
        i->step_non_finite = flags & 2;
        BUNDLE_RETURN_IF_ERROR(GetInt(r, what, &i->linear_iterations));
        for (double* v : {&i->lambda, &i->time_s, &i->cumulative_time_s}) {
          BUNDLE_RETURN_IF_ERROR(r->F64(what, v));
        }
        return Status::Ok();
      });
}

void Put(ByteWriter* w, const CorrespondenceStats& s) {
  for (int v : {s.num_pairs, s.num_accepted, s.counts.raw, s.counts.kabsch,
                s.counts.degenerate, s.counts.surface_area,
                s.counts.dense_verify, s.num_removed_by_residual}) {
    w->Le<int32_t>(v);
  }
  w->Le<uint64_t>(s.rejected_at.size());
  for (const auto& [stage, count] : s.rejected_at) {
    w->String(stage);
    w->Le<int32_t>(count);
  }
}
Status Get(ByteReader* r, const std::string& what, CorrespondenceStats* s) {
  for (int* v :
       {&s->num_pairs, &s->num_accepted, &s->counts.raw, &s->counts.kabsch,
        &s->counts.degenerate, &s->counts.surface_area, &s->counts.dense_verify,
        &s->num_removed_by_residual}) {
    BUNDLE_RETURN_IF_ERROR(GetInt(r, what, v));
  }
  uint64_t count = 0;
  BUNDLE_RETURN_IF_ERROR(r->Le(what + " stages", &count));
  BUNDLE_RETURN_IF_ERROR(r->Count(what + " stages", count, 8));
  for (uint64_t k = 0; k < count; ++k) {
    std::string stage;
    int n = 0;
    BUNDLE_RETURN_IF_ERROR(r->String(what + " stage", &stage));
    BUNDLE_RETURN_IF_ERROR(GetInt(r, what + " stage count", &n));
    // Written in map order: a repeated or unordered stage is corrupt.
    if (!s->rejected_at.empty() && !(s->rejected_at.rbegin()->first < stage)) {
      return r->Error(what + ": stage '" + stage + "' out of order");
    }
    s->rejected_at[stage] = n;
  }
  return Status::Ok();
}

void Put(ByteWriter* w, const ChunkSummary& s) {
  for (int v :
       {s.index, s.first_frame, s.last_frame, s.keyframe, s.num_valid_frames,
        s.num_keyframe_features, s.num_icp_fallback}) {
    w->Le<int32_t>(v);
  }
  Put(w, s.correspondences);
  w->String(s.solution);
  w->String(s.message);
  PutVector(w, s.solves,
            [](ByteWriter* w, const SolverSummary& solve) { Put(w, solve); });
  w->F64(s.max_residual);
}
Status Get(ByteReader* r, const std::string& what, ChunkSummary* s) {
  for (int* v : {&s->index, &s->first_frame, &s->last_frame, &s->keyframe,
                 &s->num_valid_frames, &s->num_keyframe_features,
                 &s->num_icp_fallback}) {
    BUNDLE_RETURN_IF_ERROR(GetInt(r, what, v));
  }
  BUNDLE_RETURN_IF_ERROR(
      Get(r, what + " correspondences", &s->correspondences));
  BUNDLE_RETURN_IF_ERROR(r->String(what + " solution", &s->solution));
  BUNDLE_RETURN_IF_ERROR(r->String(what + " message", &s->message));
  BUNDLE_RETURN_IF_ERROR(
      GetVector(r, what + " solve", 40, &s->solves,
                [](ByteReader* r, const std::string& what,
                   SolverSummary* solve) { return Get(r, what, solve); }));
  return r->F64(what + " max residual", &s->max_residual);
}

// What the later stages index by: sizes and frame indices consistent, so a
// crafted file is an error here, never an out-of-range access there.
Status ValidateChunkResult(const ChunkResult& c, ByteReader* r,
                           const std::string& what) {
  const size_t n = c.num_frames;
  auto bad = [&](const std::string& why) {
    return r->Error(what + ": " + why);
  };
  if (c.num_frames <= 0 || c.first_frame < 0) return bad("no frames");
  if (c.anchor_from_cam.size() != n || c.reasons.size() != n ||
      c.frame_reasons.size() != n || c.num_keypoints.size() != n) {
    return bad("per-frame lists do not have " + std::to_string(n) + " entries");
  }
  if (c.anchor < -1 || c.anchor >= c.num_frames ||
      (c.anchor >= 0 && !c.anchor_from_cam[c.anchor])) {
    return bad("anchor " + std::to_string(c.anchor) + " is not a placed frame");
  }
  if (c.first_owned < 0 || c.first_owned > c.num_frames ||
      c.dense.size() != n - c.first_owned) {
    return bad(std::to_string(c.dense.size()) + " dense caches for " +
               std::to_string(n - c.first_owned) + " owned frames");
  }
  for (const SparseCorrespondence& s : c.sparse) {
    const int i = s.frame_i - c.first_frame, j = s.frame_j - c.first_frame;
    if (i < 0 || j < 0 || i >= c.num_frames || j >= c.num_frames ||
        !c.anchor_from_cam[i] || !c.anchor_from_cam[j]) {
      return bad("correspondence between frames " + std::to_string(s.frame_i) +
                 " and " + std::to_string(s.frame_j) +
                 " outside the placed frames");
    }
  }
  return Status::Ok();
}

void Put(ByteWriter* w, const ChunkResult& c) {
  Put(w, c.summary);
  for (int v : {c.first_frame, c.num_frames, c.anchor, c.first_owned}) {
    w->Le<int32_t>(v);
  }
  PutVector(w, c.anchor_from_cam,
            [](ByteWriter* w, const std::optional<Pose3d>& p) { Put(w, p); });
  PutVector(w, c.sparse, [](ByteWriter* w, const SparseCorrespondence& s) {
    w->Le<int32_t>(s.frame_i);
    w->Le<int32_t>(s.frame_j);
    Put(w, s.point_in_cam_i);
    Put(w, s.point_in_cam_j);
  });
  w->Le<uint8_t>(c.anchor >= 0 ? 1 : 0);
  if (c.anchor >= 0) Put(w, c.keyframe);
  auto put_string = [](ByteWriter* w, const std::string& s) { w->String(s); };
  PutVector(w, c.reasons, put_string);
  PutVector(w, c.frame_reasons, put_string);
  PutVector(w, c.num_keypoints,
            [](ByteWriter* w, int n) { w->Le<int32_t>(n); });
  PutVector(w, c.dense, [](ByteWriter* w, const DenseFrame& d) { Put(w, d); });
  for (double v : {c.times.frames_s, c.times.matching_s,
                   c.times.chain_solve_verify_s, c.times.depth_timing_s}) {
    w->F64(v);
  }
}
Status Get(ByteReader* r, const std::string& what, ChunkResult* c) {
  BUNDLE_RETURN_IF_ERROR(Get(r, what + " summary", &c->summary));
  for (int* v :
       {&c->first_frame, &c->num_frames, &c->anchor, &c->first_owned}) {
    BUNDLE_RETURN_IF_ERROR(GetInt(r, what, v));
  }
  BUNDLE_RETURN_IF_ERROR(
      GetVector(r, what + " local pose", 1, &c->anchor_from_cam,
                [](ByteReader* r, const std::string& what,
                   std::optional<Pose3d>* p) { return Get(r, what, p); }));
  BUNDLE_RETURN_IF_ERROR(GetVector(
      r, what + " correspondence", 56, &c->sparse,
      [](ByteReader* r, const std::string& what, SparseCorrespondence* s) {
        BUNDLE_RETURN_IF_ERROR(GetInt(r, what, &s->frame_i));
        BUNDLE_RETURN_IF_ERROR(GetInt(r, what, &s->frame_j));
        BUNDLE_RETURN_IF_ERROR(Get(r, what, &s->point_in_cam_i));
        return Get(r, what, &s->point_in_cam_j);
      }));
  uint8_t has_keyframe = 0;
  BUNDLE_RETURN_IF_ERROR(r->Le(what + " keyframe flag", &has_keyframe));
  if (has_keyframe != (c->anchor >= 0 ? 1 : 0)) {
    return r->Error(what + ": keyframe flag " + std::to_string(has_keyframe) +
                    " for anchor " + std::to_string(c->anchor));
  }
  if (has_keyframe) {
    BUNDLE_RETURN_IF_ERROR(Get(r, what + " keyframe", &c->keyframe));
  }
  auto get_string = [](ByteReader* r, const std::string& what, std::string* s) {
    return r->String(what, s);
  };
  BUNDLE_RETURN_IF_ERROR(
      GetVector(r, what + " reason", 4, &c->reasons, get_string));
  BUNDLE_RETURN_IF_ERROR(
      GetVector(r, what + " frame reason", 4, &c->frame_reasons, get_string));
  BUNDLE_RETURN_IF_ERROR(GetVector(r, what + " keypoint count", 4,
                                   &c->num_keypoints,
                                   [](ByteReader* r, const std::string& what,
                                      int* n) { return GetInt(r, what, n); }));
  BUNDLE_RETURN_IF_ERROR(
      GetVector(r, what + " dense cache", 48, &c->dense,
                [](ByteReader* r, const std::string& what, DenseFrame* d) {
                  return Get(r, what, d);
                }));
  for (double* v : {&c->times.frames_s, &c->times.matching_s,
                    &c->times.chain_solve_verify_s, &c->times.depth_timing_s}) {
    BUNDLE_RETURN_IF_ERROR(r->F64(what + " times", v));
  }
  return ValidateChunkResult(*c, r, what);
}

}  // namespace

std::string SerializeChunkShard(const ChunkShard& shard) {
  ByteWriter payload;
  payload.String(shard.fingerprint);
  payload.Le<uint32_t>(static_cast<uint32_t>(shard.total_chunks));
  payload.Le<uint32_t>(static_cast<uint32_t>(shard.first_chunk));
  PutVector(&payload, shard.chunks,
            [](ByteWriter* w, const ChunkResult& c) { Put(w, c); });
  const std::string& bytes = payload.bytes();
  ByteWriter w;
  w.Bytes(kMagic, 8);
  w.Le<uint32_t>(kChunkShardVersion);
  w.Le<uint64_t>(bytes.size());
  w.Le<uint32_t>(Crc32(bytes.data(), bytes.size()));
  w.Bytes(bytes.data(), bytes.size());
  w.Bytes(kEnd, 4);
  return w.Take();
}

StatusOr<ChunkShard> DeserializeChunkShard(const std::string& bytes,
                                           const std::string& source) {
  ByteReader header(bytes, source);
  std::string magic;
  BUNDLE_RETURN_IF_ERROR(header.Bytes("magic", 8, &magic));
  if (magic != std::string(kMagic, 8)) {
    return DataError(source +
                     ": not a bundlekit shard file (magic is not "
                     "BNDLCHNK)");
  }
  uint32_t version = 0;
  BUNDLE_RETURN_IF_ERROR(header.Le("version", &version));
  if (version != kChunkShardVersion) {
    return DataError(
        source + ": shard format version " + std::to_string(version) +
        (version > kChunkShardVersion ? " is newer than" : " is not") +
        " the version this build reads (" + std::to_string(kChunkShardVersion) +
        ")");
  }
  uint64_t size = 0;
  uint32_t crc = 0;
  BUNDLE_RETURN_IF_ERROR(header.Le("payload size", &size));
  BUNDLE_RETURN_IF_ERROR(header.Le("checksum", &crc));
  BUNDLE_RETURN_IF_ERROR(header.Need(size, "payload"));
  std::string payload;
  BUNDLE_RETURN_IF_ERROR(header.Bytes("payload", size, &payload));
  std::string end;
  BUNDLE_RETURN_IF_ERROR(header.Bytes("end marker", 4, &end));
  if (end != std::string(kEnd, 4) || !header.AtEnd()) {
    return header.Error("no end marker right after the payload");
  }
  if (Crc32(payload.data(), payload.size()) != crc) {
    return DataError(source + ": checksum mismatch (the file is corrupt)");
  }
  ByteReader r(payload, source + " payload");
  ChunkShard shard;
  uint32_t total = 0, first = 0;
  BUNDLE_RETURN_IF_ERROR(r.String("fingerprint", &shard.fingerprint));
  BUNDLE_RETURN_IF_ERROR(r.Le("total chunks", &total));
  BUNDLE_RETURN_IF_ERROR(r.Le("first chunk", &first));
  BUNDLE_RETURN_IF_ERROR(
      GetVector(&r, "chunk", 100, &shard.chunks,
                [](ByteReader* r, const std::string& what, ChunkResult* c) {
                  return Get(r, what, c);
                }));
  if (!r.AtEnd()) return r.Error("bytes after the last chunk");
  if (total > (1u << 30) ||
      static_cast<uint64_t>(first) + shard.chunks.size() > total) {
    return DataError(source + ": chunks " + std::to_string(first) + ".." +
                     std::to_string(first + shard.chunks.size()) +
                     " outside the sequence's " + std::to_string(total));
  }
  shard.total_chunks = static_cast<int>(total);
  shard.first_chunk = static_cast<int>(first);
  for (size_t k = 0; k < shard.chunks.size(); ++k) {
    if (shard.chunks[k].summary.index !=
        shard.first_chunk + static_cast<int>(k)) {
      return DataError(source + ": chunk " + std::to_string(k) +
                       " of the file is numbered " +
                       std::to_string(shard.chunks[k].summary.index) +
                       ", expected " + std::to_string(shard.first_chunk + k));
    }
  }
  return shard;
}

Status WriteChunkShard(const std::string& path, const ChunkShard& shard) {
  return WriteFileAtomically(path, SerializeChunkShard(shard));
}

StatusOr<ChunkShard> ReadChunkShard(const std::string& path) {
  StatusOr<std::string> bytes = ReadFileToString(path);
  if (!bytes.ok()) return bytes.status();
  return DeserializeChunkShard(*bytes, path);
}

}  // namespace bundle
