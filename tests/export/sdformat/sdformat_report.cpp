// Load an SDF or URDF file with libsdformat and print what it found as one JSON object:
// the parser's errors (warnings count as errors) and every world, model, link, joint
// and geometry, with link poses and joint axes resolved in their model's frame.
// Built by tests/test_gazebo.py with g++ and `pkg-config sdformat12`.
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include <sdf/sdf.hh>

namespace {

std::string quoted(const std::string &text) {
  std::ostringstream out;
  out << '"';
  for (const unsigned char c : text) {
    if (c == '"' || c == '\\') {
      out << '\\' << c;
    } else if (c < 0x20) {
      out << "\\u" << std::hex << std::setw(4) << std::setfill('0') << int(c) << std::dec;
    } else {
      out << c;
    }
  }
  out << '"';
  return out.str();
}

std::string number(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

std::string vector(const ignition::math::Vector3d &v) {
  return "[" + number(v.X()) + "," + number(v.Y()) + "," + number(v.Z()) + "]";
}

std::string pose(const ignition::math::Pose3d &p) {
  const auto rpy = p.Rot().Euler();
  return "[" + number(p.Pos().X()) + "," + number(p.Pos().Y()) + "," + number(p.Pos().Z()) +
         "," + number(rpy.X()) + "," + number(rpy.Y()) + "," + number(rpy.Z()) + "]";
}

std::string geometry(const sdf::Geometry &geometry) {
  std::ostringstream out;
  switch (geometry.Type()) {
    case sdf::GeometryType::CYLINDER:
      out << "{\"type\":\"cylinder\",\"radius\":" << number(geometry.CylinderShape()->Radius())
          << ",\"length\":" << number(geometry.CylinderShape()->Length()) << "}";
      break;
    case sdf::GeometryType::SPHERE:
      out << "{\"type\":\"sphere\",\"radius\":" << number(geometry.SphereShape()->Radius())
          << "}";
      break;
    case sdf::GeometryType::MESH:
      out << "{\"type\":\"mesh\",\"uri\":" << quoted(geometry.MeshShape()->Uri())
          << ",\"file\":" << quoted(geometry.MeshShape()->FilePath()) << "}";
      break;
    case sdf::GeometryType::PLANE:
      out << "{\"type\":\"plane\",\"normal\":" << vector(geometry.PlaneShape()->Normal()) << "}";
      break;
    default:
      out << "{\"type\":\"other\"}";
  }
  return out.str();
}

template <typename Shapes>
std::string shapes(const sdf::Link &link, uint64_t count, Shapes byIndex) {
  std::string out = "[";
  for (uint64_t i = 0; i < count; ++i) {
    const auto *shape = byIndex(link, i);
    out += (i ? "," : "") + std::string("{\"name\":") + quoted(shape->Name()) +
           ",\"geometry\":" + geometry(*shape->Geom()) + "}";
  }
  return out + "]";
}

std::string link(const sdf::Link &link) {
  ignition::math::Pose3d inModel;
  link.SemanticPose().Resolve(inModel, "__model__");
  const auto &inertial = link.Inertial();
  const auto moi = inertial.Moi();  // about the centre of mass, in link-frame axes
  std::ostringstream out;
  out << "{\"name\":" << quoted(link.Name()) << ",\"pose\":" << pose(inModel)
      << ",\"mass\":" << number(inertial.MassMatrix().Mass())
      << ",\"centre_of_mass\":" << vector(inertial.Pose().Pos()) << ",\"inertia\":[";
  for (int row = 0; row < 3; ++row) {
    out << (row ? "," : "") << "[" << number(moi(row, 0)) << "," << number(moi(row, 1)) << ","
        << number(moi(row, 2)) << "]";
  }
  out << "],\"collisions\":"
      << shapes(link, link.CollisionCount(),
                [](const sdf::Link &l, uint64_t i) { return l.CollisionByIndex(i); })
      << ",\"visuals\":"
      << shapes(link, link.VisualCount(),
                [](const sdf::Link &l, uint64_t i) { return l.VisualByIndex(i); })
      << "}";
  return out.str();
}

std::string type(const sdf::Joint &joint) {
  switch (joint.Type()) {
    case sdf::JointType::CONTINUOUS: return "continuous";
    case sdf::JointType::FIXED: return "fixed";
    case sdf::JointType::PRISMATIC: return "prismatic";
    case sdf::JointType::REVOLUTE: return "revolute";
    default: return "other";
  }
}

std::string joint(const sdf::Joint &joint) {
  std::ostringstream out;
  out << "{\"name\":" << quoted(joint.Name()) << ",\"parent\":" << quoted(joint.ParentLinkName())
      << ",\"child\":" << quoted(joint.ChildLinkName()) << ",\"type\":" << quoted(type(joint));
  if (const auto *axis = joint.Axis(0)) {
    ignition::math::Vector3d xyz;
    axis->ResolveXyz(xyz, "__model__");
    out << ",\"axis\":" << vector(xyz) << ",\"lower\":" << number(axis->Lower())
        << ",\"upper\":" << number(axis->Upper())
        << ",\"max_velocity\":" << number(axis->MaxVelocity())
        << ",\"effort\":" << number(axis->Effort());
  }
  out << "}";
  return out.str();
}

std::string model(const sdf::Model &model) {
  std::ostringstream out;
  out << "{\"name\":" << quoted(model.Name()) << ",\"static\":" << (model.Static() ? "true" : "false")
      << ",\"pose\":" << pose(model.RawPose()) << ",\"links\":[";
  for (uint64_t i = 0; i < model.LinkCount(); ++i) {
    out << (i ? "," : "") << link(*model.LinkByIndex(i));
  }
  out << "],\"joints\":[";
  for (uint64_t i = 0; i < model.JointCount(); ++i) {
    out << (i ? "," : "") << joint(*model.JointByIndex(i));
  }
  out << "],\"models\":[";
  for (uint64_t i = 0; i < model.ModelCount(); ++i) {
    out << (i ? "," : "") << ::model(*model.ModelByIndex(i));
  }
  out << "]}";
  return out.str();
}

std::string world(const sdf::World &world) {
  std::ostringstream out;
  out << "{\"name\":" << quoted(world.Name()) << ",\"lights\":[";
  for (uint64_t i = 0; i < world.LightCount(); ++i) {
    out << (i ? "," : "") << quoted(world.LightByIndex(i)->Name());
  }
  out << "],\"models\":[";
  for (uint64_t i = 0; i < world.ModelCount(); ++i) {
    out << (i ? "," : "") << model(*world.ModelByIndex(i));
  }
  out << "]}";
  return out.str();
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 2) {
    std::cerr << "usage: " << argv[0] << " FILE.sdf|FILE.urdf\n";
    return 2;
  }
  sdf::ParserConfig config;
  config.SetWarningsPolicy(sdf::EnforcementPolicy::ERR);
  config.SetUnrecognizedElementsPolicy(sdf::EnforcementPolicy::ERR);
  sdf::Root root;
  const sdf::Errors errors = root.Load(argv[1], config);

  std::cout << "{\"errors\":[";
  for (size_t i = 0; i < errors.size(); ++i) {
    std::ostringstream message;
    message << errors[i];
    std::cout << (i ? "," : "") << quoted(message.str());
  }
  std::cout << "],\"worlds\":[";
  for (uint64_t i = 0; i < root.WorldCount(); ++i) {
    std::cout << (i ? "," : "") << world(*root.WorldByIndex(i));
  }
  std::cout << "],\"model\":" << (root.Model() ? model(*root.Model()) : "null") << "}\n";
  return 0;
}
