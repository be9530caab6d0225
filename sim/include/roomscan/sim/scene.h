// SPDX-License-Identifier: BSD-3-Clause
// A 3D scene for the virtual tilting scanner, read from JSON.
#pragma once

#include <roomscan/sim/ray_caster.h>
#include <roomscan/plane.h>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include <string>
#include <vector>

namespace roomscan {

/** \brief One surface of the scene: the unit of ground truth. */
struct SceneFace
{
  int id = -1;                                       ///< index in Scene::faces
  std::string name;                                  ///< "<primitive id>/<face>", e.g. "desk1/+z", "room/floor"
  PlaneClass label = PlaneClass::other;              ///< semantic class
  bool planar = true;                                ///< false for cylinder sides and meshes
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(); ///< world frame (planar faces), any orientation
  double d = 0.0;                                    ///< <normal, x> = d on the face [m]
};

/** \brief Ground truth of one cylinder primitive (a side face and a top disc), in the frame it is given in. */
struct SceneCylinder
{
  std::string id;                                  ///< the primitive's id, e.g. "dustbin"
  Eigen::Vector3d base = Eigen::Vector3d::Zero();  ///< centre of the bottom disc [m]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ(); ///< unit axis, from the base to the top
  double radius = 0.0;                             ///< [m]
  double height = 0.0;                             ///< length along the axis from the base [m]
  int side_face = -1;                              ///< scene face id of the side
  int top_face = -1;                               ///< scene face id of the top disc
};

/** \brief Ground truth of one box primitive, in the frame it is given in. */
struct SceneBox
{
  std::string id;                                     ///< the primitive's id, e.g. "desk1_leg2"
  Eigen::Vector3d center = Eigen::Vector3d::Zero();   ///< [m]
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity(); ///< columns: the box's unit x, y, z axes
  Eigen::Vector3d size = Eigen::Vector3d::Zero();     ///< full edge lengths along axes' columns [m]
  int first_face = -1; ///< scene face id of its +x face; +x -x +y -y +z -z follow in that order
};

/** \brief The cylinders and boxes of a scene (the solid primitives), in one frame. */
struct SceneSolids
{
  std::vector<SceneCylinder> cylinders; ///< in scene order
  std::vector<SceneBox> boxes;          ///< in scene order
};

/** \brief A scene: faces (ground truth) and the shapes that realise them.
  *
  * JSON format (units: metres and degrees):
  * \code
  * { "name": "office",
  *   "scanner": { "position": [x, y, z], "yaw_deg": 0 },            // default scanner pose (tilt axis centre)
  *   "primitives": [
  *     { "type": "room", "id": "room", "center": [x,y,z], "size": [sx,sy,sz], "yaw_deg": 0,
  *       "holes": [ { "face": "+x", "rect": [u0, v0, u1, v1] } ] },  // floor, ceiling, 4 walls seen from inside
  *     { "type": "box", "id": "desk", "center": [..], "size": [..], "yaw_deg": 0, "rpy_deg": [r, p, y],
  *       "class": "other", "face_classes": { "+z": "table" } },      // faces +x -x +y -y +z -z (box frame)
  *     { "type": "rectangle", "id": "door", "corner": [..], "edge_u": [..], "edge_v": [..], "class": "door",
  *       "holes": [[u0, v0, u1, v1]] },
  *     { "type": "cylinder", "id": "bin", "base": [..], "radius": r, "height": h, "class": "other" },
  *     { "type": "mesh", "id": "chair", "file": "chair.ply", "position": [..], "yaw_deg": 0, "scale": 1 } ] }
  * \endcode
  * Room wall holes are given in metres: u along the wall from its left end as seen from inside the room,
  * v up from the floor. Rectangle holes: metres along edge_u and edge_v from the corner.
  * Meshes load through PCL/VTK (PLY, OBJ, STL); a mesh is one non-planar face.
  */
class Scene
{
public:
  /** \brief Parses a scene. \param[in] source name used in error messages (the file path).
    * \param[in] base_dir directory relative mesh files are resolved against.
    * \throws DataError naming the source, the primitive and the problem.
    */
  static Scene fromJson(const nlohmann::json& j, const std::string& source, const std::string& base_dir = ".");

  /** \brief Loads a scene file, or a built-in scene by name ("office", "corridor", "hall").
    * \throws IOError (unreadable file), DataError (bad content)
    */
  static Scene load(const std::string& name_or_path);

  /** \brief Path of a built-in scene file (data/scenes/NAME.json), "" when unknown. */
  static std::string builtinPath(const std::string& name);

  const std::string& name() const { return name_; }
  const std::vector<SceneFace>& faces() const { return faces_; }
  const RayCaster& caster() const { return caster_; }
  /** \brief Default scanner position (tilt axis centre, world frame) [m] and yaw [rad]. */
  const Eigen::Vector3d& defaultPosition() const { return default_position_; }
  double defaultYaw() const { return default_yaw_; }

  /** \brief The cylinders and boxes of the scene (world frame). */
  const SceneSolids& solids() const { return solids_; }

  /** \brief The same solids in another frame. \param[in] frame_to_scene maps that frame's points into the scene. */
  SceneSolids solidsInFrame(const Eigen::Isometry3d& frame_to_scene) const;

  /** \brief Index in solids().cylinders of the cylinder that owns scene face `face`, -1 when none does. */
  int cylinderOfFace(int face) const;
  /** \brief Index in solids().boxes of the box that owns scene face `face`, -1 when none does. */
  int boxOfFace(int face) const;

  /** \brief True when p lies inside some room primitive (or the scene has no rooms). */
  bool insideRoom(const Eigen::Vector3d& p) const;

private:
  struct RoomBox
  {
    Eigen::Vector3d center, half;
    double yaw;
  };
  std::string name_;
  std::vector<SceneFace> faces_;
  RayCaster caster_;
  std::vector<RoomBox> rooms_;
  SceneSolids solids_;
  Eigen::Vector3d default_position_ = Eigen::Vector3d::Zero();
  double default_yaw_ = 0.0;
};

} // namespace roomscan
