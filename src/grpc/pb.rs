//! The generated protobuf messages, client and server of `proto/veer/v1/planner.proto`.
#![allow(missing_docs, clippy::pedantic, reason = "generated code")]

tonic::include_proto!("veer.v1");

/// The encoded file descriptor set, for server reflection.
pub const FILE_DESCRIPTOR_SET: &[u8] = tonic::include_file_descriptor_set!("veer_descriptor");
