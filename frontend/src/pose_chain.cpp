// Keyframe chain covariances: propagation along parents, composition, relative motion through the common keyframe.
#include "vinav/frontend/pose_chain.h"

#include <stdexcept>
#include <string>

namespace vinav {

namespace {
/// A frame that became keyframe k is keyframe k itself (so its own edge is not counted twice).
ChainLink as_node(const ChainLink& f) {
  if (f.becomes_keyframe < 0) return f;
  ChainLink n;
  n.keyframe = f.becomes_keyframe;
  return n;
}

/// *dst += J · src, merged by keyframe.
void add_terms(const Mat6& J, const DepthFieldTerms& src, DepthFieldTerms* dst) {
  for (const DepthFieldTerm& t : src) {
    auto it = dst->begin();
    while (it != dst->end() && it->keyframe != t.keyframe) ++it;
    if (it == dst->end()) dst->push_back({t.keyframe, J * t.S});
    else it->S.noalias() += J * t.S;
  }
}

/// J_a · a ⊕ J_b · b: the terms of a pose composed of (or differenced from) two, merged by keyframe.
DepthFieldTerms composed_field(const Mat6& J_a, const DepthFieldTerms& a, const Mat6& J_b, const DepthFieldTerms& b) {
  DepthFieldTerms out;
  add_terms(J_a, a, &out);
  add_terms(J_b, b, &out);
  return out;
}

/// Σ S Sᵀ: the terms' errors are independent of each other (one per keyframe) and of the edges' own errors.
Mat6 field_covariance(const DepthFieldTerms& terms) {
  Mat6 c = Mat6::Zero();
  for (const DepthFieldTerm& t : terms) c.noalias() += t.S * t.S.transpose();
  return c;
}
}  // namespace

KeyframeChain::KeyframeChain(double shared_fraction) : shared_fraction_(shared_fraction) {
  if (!(shared_fraction >= 0.0 && shared_fraction < 1.0))
    throw std::invalid_argument("KeyframeChain: shared_fraction must be in [0, 1), got " + std::to_string(shared_fraction));
}

void KeyframeChain::add(const ChainLink& link, const Pose& T_w_c, const Mat6& cov_w) {
  if (link.becomes_keyframe < 0) return;
  const int id = link.becomes_keyframe;
  if (has(id)) throw std::invalid_argument("KeyframeChain: keyframe " + std::to_string(id) + " added twice");
  Node n;
  n.T_w_kf = T_w_c;
  if (link.keyframe < 0) {
    n.cov_w = cov_w;
  } else {
    const Node& p = node(link.keyframe);
    n.parent = link.keyframe;
    n.depth = p.depth + 1;
    n.T_parent_kf = link.T_kf_c;
    n.cov_edge = link.cov_kf_c;
    n.cov_w = compose_covariance(p.T_w_kf, p.cov_w, link.T_kf_c, link.cov_kf_c);
    n.edge_field = link.depth_field;
    Mat6 J_p, J_e;
    compose_jacobians(p.T_w_kf, link.T_kf_c, &J_p, &J_e);
    n.w_field = composed_field(J_p, p.w_field, J_e, link.depth_field);
    // Fold the old keyframes' terms into the covariance: bounded memory on a long run.
    DepthFieldTerms kept;
    for (const DepthFieldTerm& t : n.w_field) {
      if (t.keyframe < id - kCoherentKeyframes) n.cov_w.noalias() += t.S * t.S.transpose();
      else kept.push_back(t);
    }
    n.w_field = std::move(kept);
  }
  if (static_cast<int>(nodes_.size()) <= id) nodes_.resize(static_cast<size_t>(id) + 1), present_.resize(nodes_.size(), 0);
  nodes_[static_cast<size_t>(id)] = n;
  present_[static_cast<size_t>(id)] = 1;
}

bool KeyframeChain::has(int id) const {
  return id >= 0 && id < static_cast<int>(present_.size()) && present_[static_cast<size_t>(id)];
}

const KeyframeChain::Node& KeyframeChain::node(int id) const {
  if (!has(id)) throw std::out_of_range("KeyframeChain: no keyframe " + std::to_string(id));
  return nodes_[static_cast<size_t>(id)];
}

Mat6 KeyframeChain::keyframe_covariance(int id) const {
  const Node& n = node(id);
  return n.cov_w + field_covariance(n.w_field);
}
const Pose& KeyframeChain::keyframe_pose(int id) const { return node(id).T_w_kf; }

Mat6 frame_own_covariance(const Pose& T_w_c, const ChainLink& f, double shared_fraction) {
  if (f.keyframe < 0 || f.becomes_keyframe >= 0) return Mat6::Zero();
  return compose_covariance(T_w_c * f.T_kf_c.inverse(), Mat6::Zero(), f.T_kf_c, (1.0 - shared_fraction) * f.cov_kf_c);
}

Mat6 KeyframeChain::absolute_covariance(const ChainLink& f) const {
  if (f.keyframe < 0) return f.becomes_keyframe >= 0 ? keyframe_covariance(f.becomes_keyframe) : f.cov_kf_c;
  const Node& k = node(f.keyframe);
  return compose_covariance(k.T_w_kf, k.cov_w, f.T_kf_c, f.cov_kf_c) + field_covariance(absolute_field(f));
}

DepthFieldTerms KeyframeChain::absolute_field(const ChainLink& f) const {
  const Node& k = node(f.keyframe);
  Mat6 J_k, J_f;
  compose_jacobians(k.T_w_kf, f.T_kf_c, &J_k, &J_f);
  return composed_field(J_k, k.w_field, J_f, f.depth_field);
}

void KeyframeChain::relative_to_ancestor(const ChainLink& f, int ancestor, double top_edge_factor, Pose* T,
                                         Mat6* cov, DepthFieldTerms* field) const {
  *T = f.T_kf_c;
  *cov = (f.keyframe == ancestor ? top_edge_factor : 1.0) * f.cov_kf_c;
  *field = f.depth_field;
  for (int id = f.keyframe; id != ancestor;) {
    const Node& n = node(id);
    Mat6 J_edge, J_below;
    compose_jacobians(n.T_parent_kf, *T, &J_edge, &J_below);
    *field = composed_field(J_below, *field, J_edge, n.edge_field);
    *cov = compose_covariance(n.T_parent_kf, (n.parent == ancestor ? top_edge_factor : 1.0) * n.cov_edge, *T, *cov);
    *T = n.T_parent_kf * *T;
    id = n.parent;
    if (id < 0) throw std::logic_error("KeyframeChain: ancestor not on the chain");
  }
}

Mat6 KeyframeChain::relative_covariance(const ChainLink& a_in, const ChainLink& b_in) const {
  const ChainLink a = as_node(a_in), b = as_node(b_in);
  if (a.keyframe < 0 || b.keyframe < 0) return absolute_covariance(a.keyframe < 0 ? b_in : a_in);
  // The nearest common keyframe: climb the deeper chain, then both, until they meet.
  int ia = a.keyframe, ib = b.keyframe;
  while (ia != ib) {
    const Node &na = node(ia), &nb = node(ib);
    if (na.depth >= nb.depth && na.parent >= 0) ia = na.parent;
    else if (nb.parent >= 0) ib = nb.parent;
    else if (na.parent >= 0) ia = na.parent;
    else {
      // Different roots (the VO restarted): no shared part, both absolute covariances count.
      const Pose T_wa = node(a.keyframe).T_w_kf * a.T_kf_c, T_wb = node(b.keyframe).T_w_kf * b.T_kf_c;
      return compose_covariance(T_wa.inverse(), inverse_covariance(T_wa, absolute_covariance(a)), T_wb,
                                absolute_covariance(b));
    }
  }
  // A frame that is keyframe ia itself has no edge against ia's points; otherwise both edges into ia share its error.
  const bool a_is_c = a_in.becomes_keyframe == ia, b_is_c = b_in.becomes_keyframe == ia;
  const double top = a_is_c || b_is_c ? 1.0 : 1.0 - shared_fraction_;
  Pose T_ca, T_cb;
  Mat6 C_ca, C_cb;
  DepthFieldTerms F_ca, F_cb;
  relative_to_ancestor(a, ia, top, &T_ca, &C_ca, &F_ca);
  relative_to_ancestor(b, ia, top, &T_cb, &C_cb, &F_cb);
  // The depth errors both reached c through are one error each: carried coherently into T_a_b, where they cancel
  // as far as both frames moved alike.
  Mat6 J_ac, J_cb;
  compose_jacobians(T_ca.inverse(), T_cb, &J_ac, &J_cb);
  const DepthFieldTerms F_ab = composed_field(J_ac * inverse_jacobian(T_ca), F_ca, J_cb, F_cb);
  return compose_covariance(T_ca.inverse(), inverse_covariance(T_ca, C_ca), T_cb, C_cb) + field_covariance(F_ab);
}

}  // namespace vinav
