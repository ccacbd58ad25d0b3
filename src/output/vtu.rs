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

pub fn write_vtu<R: Real>(path: &Path, particles: &Particles<R>) -> io::Result<()> {
    let n = particles.len();
    let float = float_type::<R>();
    let kinds: Vec<u8> = particles.kind.iter().map(|&k| k as u8).collect();
    let connectivity: Vec<i64> = (0..n as i64).collect();
    let offsets: Vec<i64> = (1..=n as i64).collect();
    let cell_types = vec![VTK_VERTEX; n];
    let point_data = [
        array(
            "velocity",
            float,
            3,
            bytemuck::cast_slice(&particles.velocity).into(),
        ),
        array(
            "pressure",
            float,
            1,
            bytemuck::cast_slice(&particles.pressure).into(),
        ),
        array(
            "number_density",
            float,
            1,
            bytemuck::cast_slice(&particles.number_density).into(),
        ),
        array("type", "UInt8", 1, kinds.into()),
        array(
            "id",
            "UInt32",
            1,
            bytemuck::cast_slice(&particles.id).into(),
        ),
    ];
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
