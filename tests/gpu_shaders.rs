//! Every WGSL stage parses, validates and specialises with naga (no adapter needed); the WGSL
//! structs shared with Rust have the sizes of their `#[repr(C)]` twins; and, read from naga's
//! layout of each entry point, every invocation needs at most 256 B of private memory
//! (function plus private address space) and every workgroup at most 16 KiB (the error
//! bound's candidate lists live in the peak buffer, its branch-and-bound stacks in workgroup
//! memory: `STACK_DEPTH` pieces per invocation).
#![cfg(feature = "gpu")]

use trajswarm::eval::gpu::{
    GPU_EVALUATION_BUDGET, GpuLink, GpuParams, MAX_CANDIDATES, MAX_JOINTS, MAX_REFINE_STEPS,
    MAX_VIA, SAMPLES_PER_SPAN_RANGE, STACK_DEPTH, Shape, shaders,
};
use wgpu::naga;

/// Most private bytes per invocation.
const PRIVATE_BUDGET: u32 = 256;
/// Most workgroup bytes.
const WORKGROUP_BUDGET: u32 = 16 * 1024;

fn parse(name: &str, src: &str) -> naga::Module {
    naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{name}.wgsl: {}", e.emit_to_string(src)))
}

fn validate(name: &str, src: &str, module: &naga::Module) -> naga::valid::ModuleInfo {
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(module)
    .unwrap_or_else(|e| panic!("{name}.wgsl: {}", e.emit_to_string(src)))
}

/// `module` with its override constants set to `shape`'s values, as the pipeline sees it.
fn specialise(name: &str, src: &str, shape: Shape) -> naga::Module {
    let module = parse(name, src);
    let info = validate(name, src, &module);
    let mut constants = naga::back::PipelineConstants::default();
    for (k, v) in shape.constants() {
        constants.insert(k.to_string(), v);
    }
    let (special, _) = naga::back::pipeline_constants::process_overrides(
        &module,
        &info,
        Some((naga::ShaderStage::Compute, "main")),
        &constants,
    )
    .unwrap_or_else(|e| panic!("{name}.wgsl with {shape:?}: {e}"));
    special.into_owned()
}

/// The largest problem shape the backend accepts.
fn widest() -> Shape {
    Shape {
        n_joints: MAX_JOINTS as u32,
        n_spans: MAX_VIA as u32 - 1,
        samples_per_span: *SAMPLES_PER_SPAN_RANGE.end(),
        refine_steps: MAX_REFINE_STEPS,
    }
}

#[test]
fn every_stage_validates_and_specialises() {
    for (name, src) in shaders::ALL {
        for shape in [
            widest(),
            Shape {
                n_joints: 1,
                n_spans: 1,
                samples_per_span: 1,
                refine_steps: 0,
            },
        ] {
            let module = specialise(name, src, shape);
            validate(name, src, &module);
            let entry: Vec<_> = module
                .entry_points
                .iter()
                .map(|e| e.name.as_str())
                .collect();
            assert_eq!(entry, ["main"], "{name}.wgsl entry points");
            assert_eq!(
                module.entry_points[0].workgroup_size,
                [shaders::LANES, 1, 1],
                "{name}.wgsl workgroup size"
            );
        }
    }
}

/// Functions called anywhere in `block`.
fn callees(block: &naga::Block, out: &mut Vec<naga::Handle<naga::Function>>) {
    for stmt in block.iter() {
        match stmt {
            naga::Statement::Call { function, .. } => out.push(*function),
            naga::Statement::Block(b) => callees(b, out),
            naga::Statement::If { accept, reject, .. } => {
                callees(accept, out);
                callees(reject, out);
            }
            naga::Statement::Loop {
                body, continuing, ..
            } => {
                callees(body, out);
                callees(continuing, out);
            }
            naga::Statement::Switch { cases, .. } => {
                for c in cases {
                    callees(&c.body, out);
                }
            }
            _ => {}
        }
    }
}

/// Bytes of the local variables of `f` plus the most any chain of calls from it adds (WGSL
/// has no recursion).
fn stack_bytes(module: &naga::Module, layouter: &naga::proc::Layouter, f: &naga::Function) -> u32 {
    let own: u32 = f
        .local_variables
        .iter()
        .map(|(_, v)| layouter[v.ty].size)
        .sum();
    let mut called = Vec::new();
    callees(&f.body, &mut called);
    own + called
        .into_iter()
        .map(|h| stack_bytes(module, layouter, &module.functions[h]))
        .max()
        .unwrap_or(0)
}

/// Bytes of private memory (the private globals, and the local variables of `main` and of the
/// deepest chain of functions it calls) and of workgroup memory (the workgroup globals) one
/// invocation of `main` can use.
fn memory(module: &naga::Module) -> (u32, u32) {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).expect("layout");
    let space = |s: naga::AddressSpace| -> u32 {
        module
            .global_variables
            .iter()
            .filter(|(_, g)| g.space == s)
            .map(|(_, g)| layouter[g.ty].size)
            .sum()
    };
    let main = &module.entry_points[0].function;
    (
        stack_bytes(module, &layouter, main) + space(naga::AddressSpace::Private),
        space(naga::AddressSpace::WorkGroup),
    )
}

#[test]
fn memory_per_invocation_and_workgroup_within_budget() {
    let mut report = Vec::new();
    for (name, src) in shaders::ALL {
        let (private, workgroup) = memory(&specialise(name, src, widest()));
        report.push((name, private, workgroup));
    }
    eprintln!("{report:?}");
    for (name, private, workgroup) in report {
        assert!(private <= PRIVATE_BUDGET, "{name}: {private} B private");
        assert!(
            workgroup <= WORKGROUP_BUDGET,
            "{name}: {workgroup} B workgroup"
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
    for (name, src) in [
        ("sample_rne", shaders::SAMPLE_RNE),
        ("refine", shaders::REFINE),
    ] {
        let module = parse(name, src);
        assert_eq!(
            wgsl_size(&module, "Params"),
            size_of::<GpuParams>(),
            "{name}"
        );
        assert_eq!(wgsl_size(&module, "Link"), size_of::<GpuLink>(), "{name}");
    }
    for (name, src) in shaders::ALL {
        let module = parse(name, src);
        assert_eq!(wgsl_const_u32(&module, "MAX_JOINTS") as usize, MAX_JOINTS);
        assert_eq!(wgsl_const_u32(&module, "MAX_VIA") as usize, MAX_VIA);
        assert_eq!(wgsl_const_u32(&module, "MAX_CTRL") as usize, MAX_VIA + 4);
        assert_eq!(wgsl_const_u32(&module, "LANES"), shaders::LANES);
        assert_eq!(
            wgsl_const_u32(&module, "MAX_CANDIDATES") as usize,
            MAX_CANDIDATES
        );
        assert_eq!(wgsl_const_u32(&module, "STACK_DEPTH") as usize, STACK_DEPTH);
        assert_eq!(
            wgsl_const_u32(&module, "EVALUATION_BUDGET"),
            GPU_EVALUATION_BUDGET
        );
    }
}
