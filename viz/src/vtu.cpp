#include "mdem/viz/vtu.hpp"

#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkTypeInt32Array.h>
#include <vtkTypeInt64Array.h>
#include <vtkTypeUInt8Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkVariant.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <stdexcept>

#include "mdem/viz/atomic_file.hpp"

namespace mdem::viz {

namespace fs = std::filesystem;

namespace {

// Collects VTK's error and warning messages of one object instead of printing them to stderr.
class VtkMessages {
 public:
  explicit VtkMessages(vtkObject* o) {
    cb_->SetCallback(&VtkMessages::on_message);
    cb_->SetClientData(this);
    o->AddObserver(vtkCommand::ErrorEvent, cb_);
    o->AddObserver(vtkCommand::WarningEvent, cb_);
  }
  [[nodiscard]] const std::string& text() const { return text_; }
  [[nodiscard]] bool has_error() const { return error_; }

 private:
  static void on_message(vtkObject*, unsigned long event, void* client, void* call) {
    auto* self = static_cast<VtkMessages*>(client);
    if (event == vtkCommand::ErrorEvent) self->error_ = true;
    if (call != nullptr) {
      std::string m = static_cast<const char*>(call);
      while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
      if (!self->text_.empty()) self->text_ += "; ";
      self->text_ += m;
    }
  }
  vtkNew<vtkCallbackCommand> cb_;
  std::string text_;
  bool error_ = false;
};

vtkSmartPointer<vtkAbstractArray> to_vtk(const Field& f) {
  const auto comps = f.components;
  const auto tuples = static_cast<vtkIdType>(f.tuples());
  auto fill = [&](auto array, const auto& src) {
    array->SetName(f.name.c_str());
    array->SetNumberOfComponents(comps);
    array->SetNumberOfTuples(tuples);
    using T = std::remove_pointer_t<decltype(array->GetPointer(0))>;
    T* dst = array->GetPointer(0);
    for (std::size_t k = 0; k < src.size(); ++k) dst[k] = static_cast<T>(src[k]);
    return vtkSmartPointer<vtkAbstractArray>(array);
  };
  if (!f.integer) return fill(vtkSmartPointer<vtkDoubleArray>::New(), f.values);
  switch (f.width) {
    case IntWidth::u8: return fill(vtkSmartPointer<vtkTypeUInt8Array>::New(), f.ints);
    case IntWidth::i32: return fill(vtkSmartPointer<vtkTypeInt32Array>::New(), f.ints);
    case IntWidth::i64: break;
  }
  return fill(vtkSmartPointer<vtkTypeInt64Array>::New(), f.ints);
}

void add_arrays(vtkFieldData* dst, const FieldSet& set) {
  for (const Field& f : set.fields()) dst->AddArray(to_vtk(f));
}

void check_reserved(const FieldSet& set, const VtuOptions& o, const fs::path& path) {
  if (o.embed_docs && set.find(field_docs_name) != nullptr)
    throw std::invalid_argument("writing '" + path.string() + "': the field name '" +
                                std::string(field_docs_name) + "' is reserved for the embedded docs");
}

vtkSmartPointer<vtkUnstructuredGrid> make_grid(std::span<const double> x, std::span<const double> y,
                                               const fs::path& path) {
  if (x.size() != y.size())
    throw std::invalid_argument("writing '" + path.string() + "': x has " + std::to_string(x.size()) +
                                " values, y has " + std::to_string(y.size()));
  vtkNew<vtkDoubleArray> coords;
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(static_cast<vtkIdType>(x.size()));
  double* c = coords->GetPointer(0);
  for (std::size_t k = 0; k < x.size(); ++k) {
    c[3 * k] = x[k];
    c[3 * k + 1] = y[k];
    c[3 * k + 2] = 0.0;
  }
  vtkNew<vtkPoints> points;
  points->SetData(coords);
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->SetPoints(points);
  return grid;
}

// cells of `nodes` points each, connectivity given
void set_cells(vtkUnstructuredGrid* grid, int cell_type, vtkIdType nodes, vtkIdType cells,
               vtkIdTypeArray* connectivity) {
  vtkNew<vtkIdTypeArray> offsets;
  offsets->SetNumberOfTuples(cells + 1);
  for (vtkIdType k = 0; k <= cells; ++k) offsets->SetValue(k, k * nodes);
  vtkNew<vtkCellArray> cell_array;
  cell_array->SetData(offsets, connectivity);
  vtkNew<vtkUnsignedCharArray> types;
  types->SetNumberOfTuples(cells);
  types->FillValue(static_cast<unsigned char>(cell_type));
  grid->SetCells(types, cell_array);
}

void write_grid(const fs::path& path, vtkUnstructuredGrid* grid, const FieldSet& point_data,
                const FieldSet& cell_data, const FieldSet& field_data, const VtuOptions& o) {
  check_reserved(point_data, o, path);
  check_reserved(cell_data, o, path);
  check_reserved(field_data, o, path);
  const std::string where = path.filename().string();
  point_data.check_tuples(static_cast<std::size_t>(grid->GetNumberOfPoints()), "point data of " + where);
  cell_data.check_tuples(static_cast<std::size_t>(grid->GetNumberOfCells()), "cell data of " + where);
  if (o.compress && (o.compression_level < 1 || o.compression_level > 9))
    throw std::invalid_argument("writing '" + path.string() + "': compression_level must be in 1..9, got " +
                                std::to_string(o.compression_level));

  add_arrays(grid->GetPointData(), point_data);
  add_arrays(grid->GetCellData(), cell_data);
  vtkNew<vtkFieldData> fd;
  add_arrays(fd, field_data);
  if (o.embed_docs) {
    vtkNew<vtkStringArray> docs;
    docs->SetName(field_docs_name);
    auto add_docs = [&](const FieldSet& set, const char* where) {
      for (const Field& f : set.fields()) docs->InsertNextValue(f.name + " (" + where + "): " + f.doc);
    };
    add_docs(point_data, "point");
    add_docs(cell_data, "cell");
    add_docs(field_data, "field");
    fd->AddArray(docs);
  }
  grid->SetFieldData(fd);

  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  VtkMessages messages(writer);
  writer->SetInputData(grid);
  writer->SetHeaderTypeToUInt64();
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  if (o.compress) {
    writer->SetCompressorTypeToZLib();
    writer->SetCompressionLevel(o.compression_level);
  } else {
    writer->SetCompressorTypeToNone();
  }
  writer->WriteToOutputStringOn();
  if (writer->Write() != 1 || messages.has_error())
    throw std::runtime_error("VTK could not write '" + path.string() + "': " + messages.text());
  write_text_atomic(path, writer->GetOutputString());
}

}  // namespace

void write_points_vtu(const fs::path& path, std::span<const double> x, std::span<const double> y,
                      const FieldSet& point_data, const FieldSet& field_data, const VtuOptions& options) {
  auto grid = make_grid(x, y, path);
  const auto n = static_cast<vtkIdType>(x.size());
  vtkNew<vtkIdTypeArray> connectivity;
  connectivity->SetNumberOfTuples(n);
  for (vtkIdType k = 0; k < n; ++k) connectivity->SetValue(k, k);
  set_cells(grid, VTK_VERTEX, 1, n, connectivity);
  write_grid(path, grid, point_data, FieldSet{}, field_data, options);
}

void write_lines_vtu(const fs::path& path, std::span<const double> x, std::span<const double> y,
                     std::span<const std::uint32_t> a, std::span<const std::uint32_t> b,
                     const FieldSet& cell_data, const FieldSet& field_data, const FieldSet& point_data,
                     const VtuOptions& options) {
  auto grid = make_grid(x, y, path);
  if (a.size() != b.size())
    throw std::invalid_argument("writing '" + path.string() + "': " + std::to_string(a.size()) +
                                " line starts but " + std::to_string(b.size()) + " line ends");
  const auto n = static_cast<vtkIdType>(a.size());
  vtkNew<vtkIdTypeArray> connectivity;
  connectivity->SetNumberOfTuples(2 * n);
  for (vtkIdType k = 0; k < n; ++k) {
    if (a[k] >= x.size() || b[k] >= x.size())
      throw std::invalid_argument("writing '" + path.string() + "': line " + std::to_string(k) + " (" +
                                  std::to_string(a[k]) + ", " + std::to_string(b[k]) +
                                  ") refers to a point beyond the " + std::to_string(x.size()) + " points");
    connectivity->SetValue(2 * k, a[k]);
    connectivity->SetValue(2 * k + 1, b[k]);
  }
  set_cells(grid, VTK_LINE, 2, n, connectivity);
  write_grid(path, grid, point_data, cell_data, field_data, options);
}

// ---- reading back ---------------------------------------------------------------------------

namespace {

bool is_integer_type(int t) {
  switch (t) {
    case VTK_CHAR: case VTK_SIGNED_CHAR: case VTK_UNSIGNED_CHAR: case VTK_SHORT:
    case VTK_UNSIGNED_SHORT: case VTK_INT: case VTK_UNSIGNED_INT: case VTK_LONG:
    case VTK_UNSIGNED_LONG: case VTK_LONG_LONG: case VTK_UNSIGNED_LONG_LONG: case VTK_ID_TYPE:
      return true;
    default:
      return false;
  }
}

std::vector<ArraySummary> summarise(vtkFieldData* fd) {
  std::vector<ArraySummary> out;
  if (fd == nullptr) return out;
  for (int k = 0; k < fd->GetNumberOfArrays(); ++k) {
    vtkAbstractArray* a = fd->GetAbstractArray(k);
    ArraySummary s;
    s.name = a->GetName() != nullptr ? a->GetName() : "";
    s.type = a->GetDataTypeAsString();
    s.components = a->GetNumberOfComponents();
    s.tuples = static_cast<std::size_t>(a->GetNumberOfTuples());
    const vtkIdType n = a->GetNumberOfValues();
    if (auto* str = vtkStringArray::SafeDownCast(a)) {
      for (vtkIdType v = 0; v < n; ++v) s.strings.push_back(str->GetValue(v));
    } else if (auto* da = vtkDataArray::SafeDownCast(a)) {
      s.integer = is_integer_type(da->GetDataType());
      s.values.resize(static_cast<std::size_t>(n));
      for (vtkIdType v = 0; v < n; ++v) {
        s.values[v] = da->GetComponent(v / s.components, static_cast<int>(v % s.components));
        if (s.integer) s.ints.push_back(da->GetVariantValue(v).ToTypeInt64());
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace

const ArraySummary* VtuSummary::find(const std::vector<ArraySummary>& arrays, std::string_view name) {
  for (const ArraySummary& a : arrays)
    if (a.name == name) return &a;
  return nullptr;
}

VtuSummary read_vtu_summary(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw std::runtime_error("cannot read '" + path.string() + "': no such file");
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  VtkMessages messages(reader);
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  if (reader->GetErrorCode() != 0 || messages.has_error() || grid == nullptr)
    throw std::runtime_error("VTK could not read '" + path.string() + "': " + messages.text());

  VtuSummary s;
  s.points = static_cast<std::size_t>(grid->GetNumberOfPoints());
  s.cells = static_cast<std::size_t>(grid->GetNumberOfCells());
  s.xyz.resize(3 * s.points);
  for (vtkIdType k = 0; k < grid->GetNumberOfPoints(); ++k) grid->GetPoint(k, &s.xyz[3 * k]);
  for (vtkIdType k = 0; k < grid->GetNumberOfCells(); ++k) s.cell_types.push_back(grid->GetCellType(k));
  if (vtkCellArray* cells = grid->GetCells()) {
    vtkDataArray* off = cells->GetOffsetsArray();
    vtkDataArray* con = cells->GetConnectivityArray();
    for (vtkIdType k = 0; k < off->GetNumberOfValues(); ++k)
      s.offsets.push_back(static_cast<std::int64_t>(off->GetComponent(k, 0)));
    for (vtkIdType k = 0; k < con->GetNumberOfValues(); ++k)
      s.connectivity.push_back(static_cast<std::int64_t>(con->GetComponent(k, 0)));
  }
  s.point_data = summarise(grid->GetPointData());
  s.cell_data = summarise(grid->GetCellData());
  s.field_data = summarise(grid->GetFieldData());
  return s;
}

}  // namespace mdem::viz
