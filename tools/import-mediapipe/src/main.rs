//! `oris-import-mediapipe PACKAGE_DIR OUTPUT.obj`
//!
//! Reads the unpacked `@mediapipe/face_mesh` npm package (the `package/`
//! folder of `npm pack` + `tar xzf`) and writes its canonical face mesh as a
//! Wavefront OBJ. See the library docs (`src/lib.rs`) for where the mesh is
//! found and `tools/import-mediapipe.sh` for the reproducible run.

use std::path::PathBuf;
use std::process::ExitCode;

const USAGE: &str = concat!(
    "usage: oris-import-mediapipe PACKAGE_DIR OUTPUT.obj\n",
    "  PACKAGE_DIR  the unpacked npm package folder (`package/` from `npm pack @mediapipe/face_mesh@VERSION`)\n",
    "  OUTPUT.obj   where to write the canonical face mesh (written via a temp file + rename)",
);

fn main() -> ExitCode {
    let args: Vec<_> = std::env::args_os().skip(1).collect();
    if args.iter().any(|a| a == "-h" || a == "--help") {
        println!("{USAGE}");
        return ExitCode::SUCCESS;
    }
    let [package_dir, out] = args.as_slice() else {
        eprintln!("error: expected 2 arguments, got {}\n{USAGE}", args.len());
        return ExitCode::from(2);
    };
    let (package_dir, out) = (PathBuf::from(package_dir), PathBuf::from(out));
    let result = oris_import_mediapipe::import(&package_dir).and_then(|(mesh, prov, obj)| {
        oris_import_mediapipe::write_atomically(&out, &obj)?;
        Ok((mesh, prov))
    });
    match result {
        Ok((mesh, prov)) => {
            let names = |w: &[oris_import_mediapipe::pb::WireType]| {
                w.iter().map(|w| w.name()).collect::<Vec<_>>().join(" + ")
            };
            eprintln!(
                "{}@{}: {} bytes [{}, {}) -> {}: {} vertices, {} triangles \
                 (vertex_buffer {}, index_buffer {}; vertex_type {}, primitive_type {})",
                prov.package,
                prov.version,
                oris_import_mediapipe::DATA_FILE,
                prov.entry.start,
                prov.entry.end,
                out.display(),
                mesh.positions.len(),
                mesh.triangles.len(),
                names(&mesh.vertex_wire),
                names(&mesh.index_wire),
                if mesh.vertex_type_present {
                    "VERTEX_PT (0)"
                } else {
                    "absent = VERTEX_PT"
                },
                if mesh.primitive_type_present {
                    "TRIANGLE (0)"
                } else {
                    "absent = TRIANGLE"
                },
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
