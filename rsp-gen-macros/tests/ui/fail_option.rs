mod robot {
    rsp_gen_macros::model!("tests/ui/graphs/small.json", interface = true);
}

fn main() {}
