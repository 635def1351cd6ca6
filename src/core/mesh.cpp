// A convex mesh as the contact surface: coal's signed GJK/EPA distance between the mesh's
// convex hull and a point, the same library calls as vicontrol/environment/mesh.py (so both
// engines get the same numbers). One translation unit of its own: coal's headers stay here.
#include <coal/BVH/BVH_model.h>
#include <coal/collision_data.h>
#include <coal/distance.h>
#include <coal/shape/geometric_shapes.h>

#include "plant.hpp"

namespace vc {

struct MeshDistance {
  std::shared_ptr<coal::BVHModel<coal::OBBRSS>> bvh;  // owns the hull
  std::shared_ptr<coal::ConvexBase> hull;
  coal::Sphere point{0.0};
  coal::DistanceRequest request;
  coal::DistanceResult result;
};

std::shared_ptr<MeshDistance> make_mesh(const RowMat& vertices, const RowMat& faces,
                                        double gjk_tolerance, double epa_tolerance) {
  auto mesh = std::make_shared<MeshDistance>();
  mesh->bvh = std::make_shared<coal::BVHModel<coal::OBBRSS>>();
  coal::MatrixX3s v = vertices;
  coal::Matrixx3i f = faces.cast<Eigen::DenseIndex>();
  mesh->bvh->beginModel(unsigned(f.rows()), unsigned(v.rows()));
  mesh->bvh->addVertices(v);
  mesh->bvh->addTriangles(f);
  mesh->bvh->endModel();
  mesh->bvh->buildConvexHull(true, "Qt");
  mesh->hull = mesh->bvh->convex;
  mesh->request.enable_signed_distance = true;
  mesh->request.gjk_tolerance = gjk_tolerance;
  mesh->request.epa_tolerance = epa_tolerance;
  return mesh;
}

double mesh_distance(MeshDistance& mesh, const Eigen::Vector3d& p, Eigen::Vector3d& n) {
  coal::Transform3s at;
  at.setTranslation(p);
  mesh.result.clear();
  const double d = coal::distance(mesh.hull.get(), coal::Transform3s::Identity(), &mesh.point,
                                  at, mesh.request, mesh.result);
  n = mesh.result.normal / mesh.result.normal.norm();
  return d;
}

}  // namespace vc
