//! Compiles `proto/veer/v1/planner.proto` with tonic's prost generator and a vendored protoc,
//! so a fresh machine needs no system protoc. Also writes the file descriptor set that gRPC
//! server reflection serves.

use std::path::PathBuf;

const PROTO: &str = "proto/veer/v1/planner.proto";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // tonic 0.14 does not emit rerun-if-changed for protos (so a changed proto would otherwise not rebuild).
    println!("cargo:rerun-if-changed={PROTO}");
    println!("cargo:rerun-if-changed=build.rs");
    let out_dir = PathBuf::from(std::env::var("OUT_DIR")?);
    let mut config = tonic_prost_build::Config::new();
    config.protoc_executable(protoc_bin_vendored::protoc_bin_path()?);
    tonic_prost_build::configure()
        // prost's codec, with undecodable requests answered INVALID_ARGUMENT.
        .codec_path("crate::grpc::codec::VeerCodec")
        .file_descriptor_set_path(out_dir.join("veer_descriptor.bin"))
        .compile_with_config(config, &[PROTO], &["proto"])?;
    Ok(())
}
