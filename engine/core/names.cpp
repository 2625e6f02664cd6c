// Public types: names of enumerations, as they appear in reports and JSON keys.
#include "collarmesh/surface_soup.hpp"

namespace collarmesh {

const char* to_string(SourceKind k) {
  switch (k) {
  case SourceKind::plc_facet:
    return "plc_facet";
  case SourceKind::mesh_face:
    return "mesh_face";
  case SourceKind::obj_group:
    return "obj_group";
  case SourceKind::medit_ref:
    return "medit_ref";
  case SourceKind::brep_face:
    return "brep_face";
  case SourceKind::brep_edge:
    return "brep_edge";
  case SourceKind::brep_solid:
    return "brep_solid";
  }
  return "unknown";
}

} // namespace collarmesh
