// Model folders as placeable meshes: names and flags from io's model database, faces from the files.
#include "scene/load.h"

#include "io/cloud_io.h"
#include "io/model_db.h"

namespace evorec::scene {

std::vector<SceneModel> LoadSceneModels(const std::string& dir) {
  io::ModelLoadOptions options;
  options.mesh_points = 1000;  // only names, files and flags are used here
  const io::ModelDatabase db = io::LoadModelDatabase(dir, options);
  std::vector<SceneModel> out;
  for (const io::Model& m : db.models) {
    SceneModel s;
    s.name = m.name;
    s.symmetric = m.symmetric;
    if (io::FileHasFaces(m.file)) {
      s.mesh = io::ReadMesh(m.file);
      // The file is in models.json's "units"; the database's cloud was scaled the same way.
      if (m.scale != 1.0) {
        for (Point& p : s.mesh.vertices) p = (p.cast<double>() * m.scale).cast<float>();
        s.mesh.origin *= m.scale;
      }
    } else {
      s.mesh.vertices = m.cloud.points;
      s.mesh.origin = m.cloud.origin;
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace evorec::scene
