//! Prints what the loader makes of `.oso` files: symbols, code, the control-flow tree and
//! the opcodes the VM lacks.
//!
//!     cargo run -p nodal-shadevm --example oso_dump -- FILE.oso...

use nodal_shadevm::oso::{self, Block, Node, OsoFile};

fn print_block(f: &OsoFile, b: &Block, depth: usize) {
    let pad = "  ".repeat(depth);
    for n in &b.nodes {
        let ins = &f.code[n.pc() as usize];
        let args: Vec<&str> = ins
            .args
            .iter()
            .map(|a| f.symbol(*a).name.as_str())
            .collect();
        match n {
            Node::Op(pc) => println!("{pad}{pc}: {} {}", ins.opcode, args.join(" ")),
            Node::Break { pc, target }
            | Node::Continue { pc, target }
            | Node::Return { pc, target } => {
                println!("{pad}{pc}: {} -> {target}", ins.opcode)
            }
            _ => {
                println!(
                    "{pad}{}: {} {} {:?}",
                    n.pc(),
                    ins.opcode,
                    args.join(" "),
                    ins.jumps
                );
                for (i, sub) in n.blocks().into_iter().enumerate() {
                    println!("{pad}  [{i}] ops {}..{}", sub.ops.start, sub.ops.end);
                    print_block(f, sub, depth + 2);
                }
            }
        }
    }
}

fn main() {
    let mut failed = false;
    for path in std::env::args().skip(1) {
        let f = match oso::load(&path) {
            Ok(f) => f,
            Err(e) => {
                eprintln!("{e}");
                failed = true;
                continue;
            }
        };
        println!(
            "{} {} (version {}.{:02}, {:?})",
            f.shader_type.name(),
            f.name,
            f.version.major,
            f.version.minor,
            f.compiled_by
        );
        for m in &f.meta {
            println!("  meta {} {} = {:?}", m.ty, m.name, m.values);
        }
        for (i, s) in f.symbols.iter().enumerate() {
            println!(
                "  #{i} {} {} {} = {:?} read={:?} write={:?}{}{}{}",
                s.kind.keyword(),
                s.ty,
                s.name,
                s.values,
                s.read,
                s.write,
                if s.derivs { " derivs" } else { "" },
                if s.initexpr { " initexpr" } else { "" },
                s.init_ops
                    .map(|r| format!(" init {}..{}", r.start, r.end))
                    .unwrap_or_default(),
            );
        }
        for s in &f.flow.sections {
            println!("code {}", s.name);
            print_block(&f, &s.body, 1);
        }
        if let Err(e) = f.check_supported() {
            println!("{e}");
        }
    }
    std::process::exit(i32::from(failed));
}
