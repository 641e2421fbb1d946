//! Every WGSL stage parses and validates with naga (no adapter needed), and the WGSL structs
//! shared with Rust have the sizes of their `#[repr(C)]` twins.
#![cfg(feature = "gpu")]

use trajswarm::eval::gpu::{GpuLink, GpuParams, MAX_JOINTS, MAX_VIA, shaders};
use wgpu::naga;

fn parse(name: &str, src: &str) -> naga::Module {
    naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{name}.wgsl: {}", e.emit_to_string(src)))
}

#[test]
fn every_stage_validates() {
    for (name, src) in shaders::ALL {
        let module = parse(name, src);
        let mut validator = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        );
        validator
            .validate(&module)
            .unwrap_or_else(|e| panic!("{name}.wgsl: {}", e.emit_to_string(src)));
        let entry: Vec<_> = module
            .entry_points
            .iter()
            .map(|e| e.name.as_str())
            .collect();
        assert_eq!(entry, ["main"], "{name}.wgsl entry points");
        assert_eq!(
            module.entry_points[0].workgroup_size,
            [shaders::WORKGROUP, 1, 1],
            "{name}.wgsl workgroup size"
        );
    }
}

/// Size of the named struct as naga lays it out.
fn wgsl_size(module: &naga::Module, name: &str) -> usize {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).expect("layout");
    let (handle, _) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("struct {name} not in the prelude"));
    layouter[handle].size as usize
}

fn wgsl_const_u32(module: &naga::Module, name: &str) -> u32 {
    let (_, c) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("const {name} not in the prelude"));
    match module.global_expressions[c.init] {
        naga::Expression::Literal(naga::Literal::U32(v)) => v,
        ref e => panic!("const {name} is {e:?}"),
    }
}

#[test]
fn struct_layouts_match_rust() {
    for (name, src) in shaders::ALL {
        let module = parse(name, src);
        assert_eq!(
            wgsl_size(&module, "Params"),
            size_of::<GpuParams>(),
            "{name}: Params"
        );
        assert_eq!(
            wgsl_size(&module, "Link"),
            size_of::<GpuLink>(),
            "{name}: Link"
        );
        assert_eq!(wgsl_const_u32(&module, "MAX_JOINTS") as usize, MAX_JOINTS);
        assert_eq!(wgsl_const_u32(&module, "MAX_VIA") as usize, MAX_VIA);
        assert_eq!(wgsl_const_u32(&module, "MAX_CTRL") as usize, MAX_VIA + 4);
        assert_eq!(
            wgsl_const_u32(&module, "MAX_UNKNOWNS") as usize,
            MAX_VIA - 2
        );
        assert_eq!(wgsl_const_u32(&module, "WORKGROUP"), shaders::WORKGROUP);
    }
}
