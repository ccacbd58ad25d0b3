//! Binary VTK XML unstructured grid (`.vtu`) with one VTK_VERTEX cell per particle, the raw
//! arrays appended after the XML header (readable by ParaView and the VTK readers).

use std::borrow::Cow;
use std::io::{self, Write};
use std::path::Path;

use mps_kernels::Real;

use super::atomic::write_atomic;
use crate::particles::Particles;

const VTK_VERTEX: u8 = 1;

/// One appended array: its XML attributes and its bytes.
struct Array<'a> {
    name: &'a str,
    vtk_type: &'a str,
    components: usize,
    bytes: Cow<'a, [u8]>,
}

fn array<'a>(
    name: &'a str,
    vtk_type: &'a str,
    components: usize,
    bytes: Cow<'a, [u8]>,
) -> Array<'a> {
    Array {
        name,
        vtk_type,
        components,
        bytes,
    }
}

fn float_type<R: Real>() -> &'static str {
    if R::NAME == "f32" {
        "Float32"
    } else {
        "Float64"
    }
}

/// `(name, VTK type, components)` of the point arrays, in file order.
fn point_layout<R: Real>() -> [(&'static str, &'static str, usize); 5] {
    let float = float_type::<R>();
    [
        ("velocity", float, 3),
        ("pressure", float, 1),
        ("number_density", float, 1),
        ("type", "UInt8", 1),
        ("id", "UInt32", 1),
    ]
}

/// The parallel file (`.pvtu`) that joins the pieces of one frame written by the ranks of a
/// distributed run, each a `.vtu` of its own particles.
pub fn write_pvtu<R: Real>(path: &Path, pieces: &[String]) -> io::Result<()> {
    write_atomic(path, |out| {
        writeln!(out, "<?xml version=\"1.0\"?>")?;
        writeln!(
            out,
            "<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" \
             header_type=\"UInt64\">"
        )?;
        writeln!(out, "  <PUnstructuredGrid GhostLevel=\"0\">")?;
        writeln!(
            out,
            "    <PPointData Scalars=\"pressure\" Vectors=\"velocity\">"
        )?;
        for (name, vtk_type, components) in point_layout::<R>() {
            writeln!(
                out,
                "      <PDataArray type=\"{vtk_type}\" Name=\"{name}\" \
                 NumberOfComponents=\"{components}\"/>"
            )?;
        }
        writeln!(out, "    </PPointData>")?;
        writeln!(out, "    <PPoints>")?;
        writeln!(
            out,
            "      <PDataArray type=\"{}\" Name=\"position\" NumberOfComponents=\"3\"/>",
            float_type::<R>()
        )?;
        writeln!(out, "    </PPoints>")?;
        for piece in pieces {
            writeln!(out, "    <Piece Source=\"{piece}\"/>")?;
        }
        writeln!(out, "  </PUnstructuredGrid>")?;
        writeln!(out, "</VTKFile>")
    })
}

pub fn write_vtu<R: Real>(path: &Path, particles: &Particles<R>) -> io::Result<()> {
    let n = particles.len();
    let float = float_type::<R>();
    let kinds: Vec<u8> = particles.kind.iter().map(|&k| k as u8).collect();
    let connectivity: Vec<i64> = (0..n as i64).collect();
    let offsets: Vec<i64> = (1..=n as i64).collect();
    let cell_types = vec![VTK_VERTEX; n];
    let bytes: [Cow<[u8]>; 5] = [
        bytemuck::cast_slice(&particles.velocity).into(),
        bytemuck::cast_slice(&particles.pressure).into(),
        bytemuck::cast_slice(&particles.number_density).into(),
        kinds.into(),
        bytemuck::cast_slice(&particles.id).into(),
    ];
    let point_data: Vec<Array> = point_layout::<R>()
        .into_iter()
        .zip(bytes)
        .map(|((name, vtk_type, components), bytes)| array(name, vtk_type, components, bytes))
        .collect();
    let points = [array(
        "position",
        float,
        3,
        bytemuck::cast_slice(&particles.position).into(),
    )];
    let cells = [
        array(
            "connectivity",
            "Int64",
            1,
            bytemuck::cast_slice(&connectivity).into(),
        ),
        array("offsets", "Int64", 1, bytemuck::cast_slice(&offsets).into()),
        array("types", "UInt8", 1, cell_types.into()),
    ];

    write_atomic(path, |out| {
        let mut offset = 0usize;
        let mut header = |arrays: &[Array], out: &mut dyn Write| -> io::Result<()> {
            for a in arrays {
                writeln!(
                    out,
                    "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" \
                     format=\"appended\" offset=\"{offset}\"/>",
                    a.vtk_type, a.name, a.components
                )?;
                offset += 8 + a.bytes.len();
            }
            Ok(())
        };
        let byte_order = if cfg!(target_endian = "little") {
            "LittleEndian"
        } else {
            "BigEndian"
        };
        writeln!(out, "<?xml version=\"1.0\"?>")?;
        writeln!(
            out,
            "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"{byte_order}\" \
             header_type=\"UInt64\">"
        )?;
        writeln!(out, "  <UnstructuredGrid>")?;
        writeln!(
            out,
            "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">"
        )?;
        writeln!(
            out,
            "      <PointData Scalars=\"pressure\" Vectors=\"velocity\">"
        )?;
        header(&point_data, out)?;
        writeln!(out, "      </PointData>")?;
        writeln!(out, "      <Points>")?;
        header(&points, out)?;
        writeln!(out, "      </Points>")?;
        writeln!(out, "      <Cells>")?;
        header(&cells, out)?;
        writeln!(out, "      </Cells>")?;
        writeln!(out, "    </Piece>")?;
        writeln!(out, "  </UnstructuredGrid>")?;
        write!(out, "  <AppendedData encoding=\"raw\">\n   _")?;
        for a in point_data.iter().chain(&points).chain(&cells) {
            out.write_all(&(a.bytes.len() as u64).to_ne_bytes())?;
            out.write_all(&a.bytes)?;
        }
        writeln!(out, "\n  </AppendedData>")?;
        writeln!(out, "</VTKFile>")
    })
}
