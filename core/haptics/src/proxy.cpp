#include "avt/haptics/proxy.h"

#include <algorithm>

namespace avt::haptics {

void GodObjectProxy::Reset(const Eigen::Vector3d& goal) {
  started_ = false;
  contact_ = false;
  penetration_ = 0.0;
  Update(goal);
}

const Eigen::Vector3d& GodObjectProxy::Update(const Eigen::Vector3d& goal) {
  const geometry::ClosestPoint at_goal = surface_->Query(goal, hint_);
  hint_ = at_goal.triangle;
  // signed distance of the goal from the offset surface, positive outside
  const double outside = at_goal.side * at_goal.distance - offset_;
  // still behind the plane of the last contact with the nearest point on a face turned the other
  // way? then the goal went through a thin part (deep behind it, the nearest point is the far
  // face) and the contact holds; beside an edge (the nearest face turned sideways) it does not
  const bool behind_last = contact_ && (goal - contact_point_).dot(normal_) < offset_ &&
                           at_goal.normal.dot(normal_) < 0.0;
  if (!started_ || (outside >= 0.0 && !behind_last)) {
    started_ = true;
    contact_ = false;
    penetration_ = 0.0;
    proxy_ = goal;
    return proxy_;
  }
  if (!contact_) {  // first contact: the plane of the surface point nearest the goal
    contact_point_ = at_goal.point;
    normal_ = at_goal.normal;
  }
  // slide: project the goal onto the contact's tangent plane and take the surface point nearest
  // that as the new contact (a step of 1 ms moves the stylus well under a millimetre, so one round
  // follows a curved surface); a point whose normal faces the other way (the far face of a thin
  // part) never replaces the contact
  const double behind_plane = (goal - contact_point_).dot(normal_) - offset_;
  const Eigen::Vector3d on_plane = behind_plane < 0.0 ? Eigen::Vector3d(goal - behind_plane * normal_) : goal;
  const geometry::ClosestPoint c = surface_->Query(on_plane, hint_);
  if (c.normal.dot(normal_) > 0.0) {
    hint_ = c.triangle;
    contact_point_ = c.point;
    normal_ = c.normal;
  }
  const double behind = (goal - contact_point_).dot(normal_) - offset_;
  contact_ = behind < 0.0;
  penetration_ = std::max(0.0, -behind);
  proxy_ = contact_ ? Eigen::Vector3d(goal - behind * normal_) : goal;
  return proxy_;
}

}  // namespace avt::haptics
