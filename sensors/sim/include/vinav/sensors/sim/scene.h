// A procedural indoor room for the RGB-D simulator: walls, floor, ceiling, furniture and wall hangings as boxes,
// ceiling lights, procedural textures (value-noise fBm, wood planks, carpet, ceiling tiles, book spines,
// posters, paintings) with muted, photograph-like colours; exact ray casting.
//
// World frame W: floor at z = 0, ceiling at z = height, walls axis-aligned. Every item is a box (yaw only), so a
// poster is a 1 cm slab on a wall and has real depth. Everything is a pure function of the options and seed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vinav/sensors/geometry.h"

namespace vinav::sim {

/// The look of a surface; the texture functions interpret the three colours (linear RGB albedo) per kind.
enum class TextureKind : std::uint8_t {
  Plaster,       ///< painted wall: a = paint, b = skirting board
  WoodFloor,     ///< planks: a, b = light/dark wood
  Carpet,        ///< carpet tiles: a = base, b = fleck
  CeilingTiles,  ///< suspended ceiling: a = tile, b = grid
  Wood,          ///< furniture wood: a, b = light/dark grain
  Fabric,        ///< woven upholstery: a = base
  Metal,         ///< painted steel cabinet with drawer lines and handles: a = paint
  Painting,      ///< framed painting: a, b, c = palette, frame from seed
  Poster,        ///< printed poster/notice: paper, title colour, text rows and a picture block
  Bookshelf,     ///< shelf case (a) full of book spines (palette from seed)
  Door,          ///< panelled door: a = paint
  Screen,        ///< monitor: dark bezel, screen showing a document
  LightPanel,    ///< emissive ceiling light: a = emitted radiance
};

struct Material {
  TextureKind kind = TextureKind::Plaster;
  Vec3 a = Vec3(0.6, 0.6, 0.6), b = Vec3(0.3, 0.3, 0.3), c = Vec3(0.5, 0.5, 0.5);
  std::uint32_t seed = 0;
};

/// A box: centre, heading (unit vector of its local +x axis in the world xy-plane, i.e. (cos yaw, sin yaw)),
/// half extents in its own frame; the material's front face is the local +x face.
struct SceneBox {
  Vec3 centre = Vec3::Zero();
  Eigen::Vector2d heading = Eigen::Vector2d(1.0, 0.0);
  Vec3 half = Vec3(0.5, 0.5, 0.5);
  int material = 0;
  std::string label;  ///< what it is ("desk top", "poster", ...), for reports
};

struct PointLight {
  Vec3 position = Vec3::Zero();
  double power = 1.0;  ///< irradiance at 1 m on a surface facing the light, relative units
};

struct RoomScene {
  Vec3 min = Vec3(-3, -3, 0), max = Vec3(3, 3, 2.8);  ///< interior of the room
  int floor_material = 0, ceiling_material = 0;
  int wall_material[4] = {0, 0, 0, 0};  ///< walls at x = min.x, x = max.x, y = min.y, y = max.y
  std::vector<Material> materials;
  std::vector<SceneBox> boxes;
  std::vector<PointLight> lights;
  double ambient = 0.35;  ///< ambient irradiance, same units as a light's
};

struct RoomSceneOptions {
  double margin_m = 1.6;           ///< distance from the path's bounding box to the walls
  double min_size_m = 5.0;         ///< minimum room length and width
  double height_m = 2.7;           ///< floor to ceiling
  double path_clearance_m = 0.55;  ///< no furniture closer than this to the path
  int interior_items = 6;          ///< attempts at free-standing furniture inside the room
  std::uint64_t seed = 1;
  bool IsValid(std::string* error) const;
};

/// Builds a furnished room around a path (samples of the robot's 2-D positions).
RoomScene make_room_scene(const std::vector<Eigen::Vector2d>& path, const RoomSceneOptions& options);

/// What a ray hits.
struct SurfaceHit {
  double t = 0.0;           ///< ray parameter (distance if the direction is a unit vector)
  Vec3 point = Vec3::Zero(), normal = Vec3::Zero();  ///< world point, outward unit normal facing the ray
  int material = 0;
  int face_axis = 0;        ///< box: local axis of the face (0 x, 1 y, 2 z); room: 0/1 walls, 2 floor/ceiling
  bool front = false;       ///< box: the local +x face; room: always false
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();    ///< texture coordinates on the face, m, from its corner
  Eigen::Vector2d size = Eigen::Vector2d::Zero();  ///< face size, m (room surfaces: the wall/floor extents)
  int box = -1;             ///< index into boxes, −1 for the room shell
};

/// Casts the ray origin + t·dir (t > 1e-9) against the room shell and the boxes (only candidate_boxes when given);
/// false when nothing is hit (an origin outside the room looking away from it).
bool intersect_scene(const RoomScene& scene, const Vec3& origin, const Vec3& dir, SurfaceHit* hit,
                     const std::vector<int>* candidate_boxes = nullptr);

/// Albedo (linear RGB, 0..1) at a hit, or emitted radiance when *emissive is set (light panels, screens);
/// footprint_m is the pixel's size on the surface, so detail finer than two pixels fades to its mean instead of
/// aliasing.
Vec3 surface_albedo(const RoomScene& scene, const SurfaceHit& hit, double footprint_m, bool* emissive = nullptr);

}  // namespace vinav::sim
