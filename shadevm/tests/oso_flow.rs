//! The structured control flow rebuilt from jump targets, on real oslc output and on
//! hand-written files whose targets do not nest.

use nodal_shadevm::oso::{
    self, Block, ErrorKind, LoopKind, MAX_NESTING, Node, OpRange, Opcode, OsoError, OsoFile,
};

fn load(name: &str) -> OsoFile {
    let path = format!("{}/tests/osl/{name}.oso", env!("CARGO_MANIFEST_DIR"));
    oso::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn range(a: u32, b: u32) -> OpRange {
    OpRange::new(a, b)
}

/// The pcs of a block's nodes.
fn pcs(b: &Block) -> Vec<u32> {
    b.nodes.iter().map(Node::pc).collect()
}

fn all_nodes(b: &Block) -> Vec<&Node> {
    let mut out = Vec::new();
    b.visit(&mut |n| out.push(n));
    out
}

#[test]
fn nested_loops_with_break_continue_and_function_returns() {
    let f = load("control");
    let main = f.flow.main().expect("main");
    assert_eq!(main.body.ops, range(0, 90));
    assert_eq!(pcs(&main.body), [0, 1, 43, 44, 57, 65, 66, 69, 82, 83, 89]);

    let Node::Loop {
        kind,
        cond,
        init,
        test,
        body,
        step,
        ..
    } = &main.body.nodes[1]
    else {
        panic!("outer for: {:?}", main.body.nodes[1]);
    };
    assert_eq!(*kind, LoopKind::For);
    assert_eq!(f.symbol(*cond).name, "$tmp2");
    assert_eq!(
        (init.ops, test.ops, body.ops, step.ops),
        (range(2, 3), range(3, 5), range(5, 41), range(41, 43))
    );
    assert_eq!(pcs(body), [5, 6, 8]);

    // `if (i == 1) continue;` jumps to the outer loop's step.
    let Node::If {
        then_block,
        else_block,
        ..
    } = &body.nodes[1]
    else {
        panic!()
    };
    assert_eq!((then_block.ops, else_block.ops), (range(7, 8), range(8, 8)));
    assert_eq!(then_block.nodes, [Node::Continue { pc: 7, target: 41 }]);

    // The inner loop: break to its DONE, continue to its STEP.
    let Node::Loop {
        body: inner,
        step: inner_step,
        ..
    } = &body.nodes[2]
    else {
        panic!()
    };
    assert_eq!(inner_step.ops, range(39, 41));
    let inner_nodes = all_nodes(inner);
    assert!(inner_nodes.contains(&&Node::Break { pc: 14, target: 41 }));
    assert!(inner_nodes.contains(&&Node::Continue { pc: 22, target: 39 }));

    // clamp01 inlined: both early returns go to the functioncall's END.
    let call = inner_nodes
        .iter()
        .find(|n| matches!(n, Node::Call { .. }))
        .expect("functioncall");
    let Node::Call {
        pc,
        function,
        body: call_body,
    } = call
    else {
        panic!()
    };
    assert_eq!(
        (*pc, function.as_deref(), call_body.ops),
        (28, Some("clamp01"), range(29, 38))
    );
    let returns: Vec<&Node> = all_nodes(call_body)
        .into_iter()
        .filter(|n| matches!(n, Node::Return { .. }))
        .collect();
    assert_eq!(
        returns,
        [
            &Node::Return { pc: 32, target: 38 },
            &Node::Return { pc: 36, target: 38 }
        ]
    );

    // while with `break` inside an `||`; do-while whose continue goes to its (empty) step.
    let Node::Loop {
        kind: LoopKind::While,
        body: wbody,
        ..
    } = &main.body.nodes[3]
    else {
        panic!()
    };
    assert!(all_nodes(wbody).contains(&&Node::Break { pc: 56, target: 57 }));
    let Node::Loop {
        kind: LoopKind::DoWhile,
        test,
        body: dbody,
        step,
        ..
    } = &main.body.nodes[4]
    else {
        panic!()
    };
    assert_eq!(
        (test.ops, dbody.ops, step.ops),
        (range(58, 60), range(60, 65), range(65, 65))
    );
    assert!(all_nodes(dbody).contains(&&Node::Continue { pc: 64, target: 65 }));

    // first_multiple: a `return` inside a `for` inside the function leaves both.
    let Node::Call {
        function, body: fm, ..
    } = &main.body.nodes[7]
    else {
        panic!()
    };
    assert_eq!(function.as_deref(), Some("first_multiple"));
    assert!(all_nodes(fm).contains(&&Node::Return { pc: 78, target: 82 }));

    // if / else if / else.
    let Node::If {
        then_block,
        else_block,
        ..
    } = &main.body.nodes[9]
    else {
        panic!()
    };
    assert_eq!(
        (then_block.ops, else_block.ops),
        (range(84, 85), range(85, 89))
    );
    let Node::If {
        then_block,
        else_block,
        ..
    } = &else_block.nodes[1]
    else {
        panic!()
    };
    assert_eq!(
        (then_block.ops, else_block.ops),
        (range(87, 88), range(88, 89))
    );
    assert_eq!(main.body.nodes[10], Node::Op(89));
}

#[test]
fn exit_and_end_are_plain_ops() {
    // vm_flow.osl ends with `if (stop) exit(); …`; the unsupported fixture no longer exits.
    let f = load("vm_flow");
    let main = f.flow.main().expect("main");
    let exits: Vec<&Node> = main
        .body
        .nodes
        .iter()
        .filter(|n| match n {
            Node::If { then_block, .. } => {
                matches!(then_block.nodes[..], [Node::Op(i)] if f.code[i as usize].opcode == Opcode::Exit)
            }
            _ => false,
        })
        .collect();
    assert_eq!(exits.len(), 1, "{:?}", main.body.nodes);
    let Some(&Node::Op(last)) = main.body.nodes.last() else {
        panic!("{:?}", main.body.nodes)
    };
    assert_eq!(f.code[last as usize].opcode, Opcode::End);
}

#[test]
fn every_section_gets_a_tree() {
    let f = load("initexpr");
    let names: Vec<&str> = f.flow.sections.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["uu", "nn", "scaled", "___main___"]);
    let scaled = f
        .flow
        .init(f.find("scaled").expect("scaled"))
        .expect("init flow");
    assert_eq!(scaled.body.ops, range(2, 4));
    assert_eq!(scaled.body.nodes, [Node::Op(2), Node::Op(3)]);
}

const HEAD: &str = "OpenShadingLanguage 1.00\nshader t\n\
    local\tint\tc\nlocal\tcolor\tcc\nconst\tstring\t$f\t\"f\"\ncode ___main___\n";

fn parse(code: &str) -> Result<OsoFile, OsoError> {
    oso::parse(format!("{HEAD}{code}").as_bytes(), "t.oso")
}

fn flow_error(code: &str) -> OsoError {
    let e = parse(code).expect_err("must not load");
    assert_eq!(e.kind, ErrorKind::ControlFlow, "{e}");
    e
}

#[test]
fn hand_written_flow_that_nests_loads() {
    let f = parse(
        "\tfor c 2 3 5 6\n\tassign c c\n\tassign c c\n\tif c 5 5\n\tbreak\n\tassign c c\n\
         \tfunctioncall $f 9\n\tif c 9 9\n\treturn\n\treturn\n\tend\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let main = f.flow.main().expect("main");
    assert_eq!(pcs(&main.body), [0, 6, 9, 10]);
    let Node::Loop {
        init,
        test,
        body,
        step,
        ..
    } = &main.body.nodes[0]
    else {
        panic!()
    };
    assert_eq!(
        (init.ops, test.ops, body.ops, step.ops),
        (range(1, 2), range(2, 3), range(3, 5), range(5, 6))
    );
    // A return outside any function ends the section.
    assert_eq!(main.body.nodes[2], Node::Return { pc: 9, target: 11 });
}

#[test]
fn targets_must_nest() {
    // else before the op itself
    let e = flow_error("\tif c 0 2\n\tassign c c\n\tend\n");
    assert_eq!(e.line, 7);
    assert!(e.message.contains("do not nest"), "{e}");
    assert!(e.to_string().starts_with("t.oso:7: "), "{e}");
    // end before else
    flow_error("\tif c 2 1\n\tassign c c\n\tend\n");
    // past the end of the section
    let e = flow_error("\tif c 1 9\n\tend\n");
    assert!(e.message.contains("[0, 2)"), "{e}");
    // a loop whose body overlaps an enclosing if's else block
    flow_error("\tif c 2 4\n\tfor c 2 3 5 5\n\tassign c c\n\tassign c c\n\tend\n");
    // a loop's targets out of order
    flow_error("\tfor c 3 2 4 4\n\tassign c c\n\tassign c c\n\tassign c c\n\tend\n");
    // a functioncall reaching past its parent
    flow_error("\tif c 2 2\n\tfunctioncall $f 3\n\tend\n");
}

#[test]
fn control_ops_need_their_shape() {
    let e = flow_error("\tif c 1\n\tend\n");
    assert!(
        e.message
            .contains("needs 1 argument(s) and 2 jump target(s) (else end), has 1 and 1"),
        "{e}"
    );
    flow_error("\tfor c 1 1 1\n\tend\n");
    flow_error("\tfunctioncall $f\n\tend\n");
    flow_error("\tif 1 1\n\tend\n");
    let e = flow_error("\tassign c c 1\n\tend\n");
    assert!(e.message.contains("is not a control op"), "{e}");
    let e = flow_error("\tbreak c\n\tend\n");
    assert!(
        e.message.contains("`break` at op 0 needs 0 argument(s)"),
        "{e}"
    );
}

#[test]
fn break_and_continue_need_a_loop() {
    let e = flow_error("\tassign c c\n\tbreak\n\tend\n");
    assert_eq!(e.line, 8);
    assert!(
        e.message.contains("`break` at op 1 is outside any loop"),
        "{e}"
    );
    let e = flow_error("\tif c 2 2\n\tcontinue\n\tend\n");
    assert!(
        e.message.contains("`continue` at op 1 is outside any loop"),
        "{e}"
    );
    // The init block of a `for` is not inside the loop yet.
    flow_error("\tfor c 2 2 2 2\n\tbreak\n\tend\n");
}

#[test]
fn conditions_are_int_or_float() {
    let e = flow_error("\tif cc 1 1\n\tend\n");
    assert!(
        e.message
            .contains("condition `cc` of `if` at op 0 is a color"),
        "{e}"
    );
    flow_error("\twhile cc 1 1 1 1\n\tend\n");
}

#[test]
fn init_sections_are_separate_scopes() {
    let src = "OpenShadingLanguage 1.00\nshader t\nparam\tint\tp\t0\nconst\tstring\t$f\t\"f\"\n\
        code p\n\tif p 1 3\n\tassign p p\ncode ___main___\n\tassign p p\n\tend\n";
    let e = oso::parse(src.as_bytes(), "t.oso").expect_err("if crosses into ___main___");
    assert_eq!(e.kind, ErrorKind::ControlFlow);
    assert!(e.message.contains("[0, 2)"), "{e}");
}

#[test]
fn nesting_is_bounded() {
    let depth = MAX_NESTING + 10;
    let n = depth as u32;
    let mut code = String::new();
    for i in 0..n {
        code.push_str(&format!("\tfunctioncall $f {}\n", 2 * n - i));
    }
    for _ in 0..n {
        code.push_str("\tassign c c\n");
    }
    code.push_str("\tend\n");
    let e = parse(&code).expect_err("too deep");
    assert_eq!(e.kind, ErrorKind::ControlFlow);
    assert!(e.message.contains("nested more than"), "{e}");

    // Just under the limit loads.
    let n = (MAX_NESTING - 1) as u32;
    let mut code = String::new();
    for i in 0..n {
        code.push_str(&format!("\tfunctioncall $f {}\n", 2 * n - i));
    }
    for _ in 0..n {
        code.push_str("\tassign c c\n");
    }
    code.push_str("\tend\n");
    parse(&code).unwrap_or_else(|e| panic!("{e}"));
}
