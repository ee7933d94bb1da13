#include "core/model/link_shapes.h"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <fstream>
#include <sstream>

#include "core/framework/errors.h"

namespace counterpoise {
namespace {

Pose ToPose(const urdf::Pose& p) {
  Pose pose;
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  pose.rotation = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  pose.translation = {p.position.x, p.position.y, p.position.z};
  return pose;
}

bool ToShape(const urdf::GeometrySharedPtr& geometry, const urdf::Pose& origin, LinkShape* shape) {
  if (!geometry) return false;
  shape->origin = ToPose(origin);
  switch (geometry->type) {
    case urdf::Geometry::BOX: {
      const auto& box = static_cast<const urdf::Box&>(*geometry);
      shape->kind = LinkShape::Kind::kBox;
      shape->size = {box.dim.x, box.dim.y, box.dim.z};
      return true;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(*geometry);
      shape->kind = LinkShape::Kind::kCylinder;
      shape->size = {cylinder.radius, cylinder.radius, cylinder.length};
      return true;
    }
    case urdf::Geometry::SPHERE: {
      const auto& sphere = static_cast<const urdf::Sphere&>(*geometry);
      shape->kind = LinkShape::Kind::kSphere;
      shape->size = Eigen::Vector3d::Constant(sphere.radius);
      return true;
    }
    case urdf::Geometry::MESH: {
      const auto& mesh = static_cast<const urdf::Mesh&>(*geometry);
      shape->kind = LinkShape::Kind::kMesh;
      shape->size = {mesh.scale.x, mesh.scale.y, mesh.scale.z};
      shape->mesh = mesh.filename;
      return true;
    }
  }
  return false;
}

}  // namespace

std::map<std::string, std::vector<LinkShape>> ReadLinkShapes(const std::string& urdf_path) {
  std::ifstream in(urdf_path);
  if (!in) throw InputError(urdf_path + ": cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text.str());
  if (!model) throw InputError(urdf_path + ": expected a URDF, found a file urdfdom does not read");
  std::map<std::string, std::vector<LinkShape>> shapes;
  for (const auto& [name, link] : model->links_) {
    std::vector<LinkShape> found;
    for (const auto& visual : link->visual_array) {
      LinkShape shape;
      if (visual && ToShape(visual->geometry, visual->origin, &shape)) found.push_back(shape);
    }
    if (found.empty()) {
      for (const auto& collision : link->collision_array) {
        LinkShape shape;
        if (collision && ToShape(collision->geometry, collision->origin, &shape)) found.push_back(shape);
      }
    }
    if (!found.empty()) shapes[name] = std::move(found);
  }
  return shapes;
}

}  // namespace counterpoise
