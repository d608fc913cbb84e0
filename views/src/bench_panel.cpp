// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/bench_panel.h"

#include <QComboBox>
#include <QDateTime>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDir>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>

#include "imuwb/device/bench_connections.h"
#include "imuwb/device/recorder.h"
#include "imuwb/protocol/decoder.h"
#include "imuwb/views/calibration_wizard.h"

namespace imuwb::views {

namespace {
enum Column { kBoard, kPort, kProtocol, kRate, kLost, kRecording, kColumns };
}

BenchPanel::BenchPanel(device::BenchConnections& boards, std::function<QString()> folder,
                       QWidget* parent)
    : QWidget(parent), boards_(boards), recording_folder_(std::move(folder)) {
    auto* layout = new QVBoxLayout(this);
    auto* intro = new QLabel(
        "Further boards on this bench, each on its own port, decoded, recorded and "
        "calibrated on its own. The main connection above feeds the views.",
        this);
    intro->setWordWrap(true);
    table_ = new QTableWidget(0, kColumns, this);
    table_->setHorizontalHeaderLabels(
        {"board", "port", "protocol", "samples/s", "lost", "recording"});
    table_->horizontalHeader()->setSectionResizeMode(kBoard, QHeaderView::Stretch);
    table_->setSelectionBehavior(QAbstractItemView::SelectRows);
    table_->setSelectionMode(QAbstractItemView::SingleSelection);
    table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    table_->verticalHeader()->hide();
    auto* add = new QPushButton("Add...", this);
    add->setToolTip("open another board's port");
    remove_ = new QPushButton("Remove", this);
    calibrate_ = new QPushButton("Calibrate...", this);
    calibrate_->setToolTip("a calibration wizard on this board's own stream");
    record_ = new QPushButton("Record", this);
    reference_ = new QPushButton("As reference", this);
    reference_->setToolTip(
        "the reference of the main board: moves this port to the Reference device dock, "
        "which aligns it with the main board and plots the filter against it");
    auto* buttons = new QHBoxLayout;
    for (QPushButton* b : {add, remove_, calibrate_, record_, reference_}) buttons->addWidget(b);
    status_ = new QLabel(this);
    status_->setWordWrap(true);
    layout->addWidget(intro);
    layout->addWidget(table_, 1);
    layout->addLayout(buttons);
    layout->addWidget(status_);
    connect(add, &QPushButton::clicked, this, &BenchPanel::showAddDialog);
    connect(remove_, &QPushButton::clicked, this, [this] { removeBoard(selectedRow()); });
    connect(calibrate_, &QPushButton::clicked, this, [this] { calibrate(selectedRow()); });
    connect(record_, &QPushButton::clicked, this, [this] {
        const QString why = toggleRecording(selectedRow());
        if (!why.isEmpty()) status_->setText(why);
    });
    // Only the buttons: a refresh that drops a row changes the selection itself.
    connect(reference_, &QPushButton::clicked, this, [this] { useAsReference(selectedRow()); });
    connect(table_, &QTableWidget::itemSelectionChanged, this, &BenchPanel::updateButtons);
    connect(&boards_, &device::BenchConnections::changed, this, &BenchPanel::refresh);
    connect(&refresh_timer_, &QTimer::timeout, this, &BenchPanel::refresh);
    refresh_timer_.start(500);
    refresh();
}

BenchPanel::~BenchPanel() {
    // The wizards read their boards' sessions: they go first.
    for (const auto& w : wizards_)
        if (w) delete w.data();
}

QString BenchPanel::addBoard(const QString& port, const QString& protocol, const QString& name,
                             qint32 baud) {
    try {
        boards_.add(port, protocol, name, baud);
    } catch (const std::exception& e) {
        status_->setText(QString("not added: ") + e.what());
        return status_->text();
    }
    status_->setText("opened " + port);
    table_->selectRow(boards_.count() - 1);
    return {};
}

void BenchPanel::removeBoard(int row) {
    if (row < 0 || row >= boards_.count()) return;
    const void* key = &boards_.session(row);
    if (const QPointer<CalibrationWizard> w = wizards_.take(key)) delete w.data();
    status_->setText("closed " + boards_.port(row));
    boards_.remove(row);
}

CalibrationWizard* BenchPanel::calibrate(int row) {
    if (row < 0 || row >= boards_.count()) return nullptr;
    device::LiveSession& session = boards_.session(row);
    QPointer<CalibrationWizard>& w = wizards_[&session];
    if (!w) {
        w = new CalibrationWizard(session, nullptr, this);
        w->setWindowFlag(Qt::Window);
    }
    // The id may have arrived from the stream since the wizard opened.
    if (w->boardId().isEmpty()) w->setBoardId(boards_.boardId(row));
    w->show();
    w->raise();
    return w;
}

QString BenchPanel::toggleRecording(int row) {
    if (row < 0 || row >= boards_.count()) return "no board chosen";
    device::LiveSession& session = boards_.session(row);
    if (session.recording()) {
        const std::uint64_t samples = session.recordedSamples();
        session.stopRecording();
        status_->setText(
            QString("%1: recording stopped, %2 samples saved").arg(boards_.port(row)).arg(samples));
        refresh();
        return {};
    }
    const QString dir = recording_folder_();
    if (!QDir().mkpath(dir)) return "cannot create the folder " + dir;
    QString id = boards_.boardId(row);
    if (id.isEmpty()) id = "board" + QString::number(row + 2);
    id.replace(':', '-');  // a file name everywhere
    const std::string name = device::unusedRecordingName(
        (dir + "/" + id + "-" + QDateTime::currentDateTime().toString("yyyyMMdd-HHmmss"))
            .toStdString());
    try {
        session.startRecording(name);
    } catch (const std::exception& e) {
        return QString("not recording: ") + e.what();
    }
    status_->setText("recording " + QString::fromStdString(name) + ".raw / .csv");
    refresh();
    return {};
}

bool BenchPanel::useAsReference(int row) {
    if (row < 0 || row >= boards_.count()) return false;
    const QString port = boards_.port(row), protocol = boards_.protocol(row);
    removeBoard(row);  // the port must be free for the reference device to open it
    status_->setText(port + " is now the main board's reference (Reference device dock)");
    emit referenceRequested(port, protocol);
    return true;
}

int BenchPanel::selectedRow() const {
    const auto rows = table_->selectionModel()->selectedRows();
    return rows.isEmpty() ? -1 : rows.front().row();
}

void BenchPanel::refresh() {
    const int n = boards_.count();
    if (table_->rowCount() != n) table_->setRowCount(n);
    auto set = [this](int r, int c, const QString& text, const QString& tip = {}) {
        QTableWidgetItem* item = table_->item(r, c);
        if (!item) table_->setItem(r, c, item = new QTableWidgetItem);
        if (item->text() != text) item->setText(text);
        item->setToolTip(tip);
    };
    for (int r = 0; r < n; ++r) {
        device::LiveSession& s = boards_.session(r);
        const device::LinkStatistics st = s.statistics();
        const QString id = boards_.boardId(r);
        set(r, kBoard, id.isEmpty() ? "(id not sent yet)" : id,
            boards_.idFromStream(r) ? "the identity the board's stream sent" : "the id given");
        set(r, kPort, boards_.port(r));
        const QString problem = boards_.linkProblem(r);
        if (!problem.isEmpty())
            set(r, kProtocol, "not connected", problem);
        else
            set(r, kProtocol,
                st.protocol.empty() ? "detecting..." : QString::fromStdString(st.protocol),
                QString::fromStdString(st.source));
        set(r, kRate, QString::number(st.samples_per_s, 'f', 0));
        set(r, kLost, QString::number(st.samples_lost));
        set(r, kRecording, s.recording() ? QString::number(s.recordedSamples()) + " samples" : "");
    }
    updateButtons();
}

void BenchPanel::updateButtons() {
    int row = selectedRow();
    if (row >= boards_.count()) row = -1;
    for (QPushButton* b : {remove_, calibrate_, record_, reference_}) b->setEnabled(row >= 0);
    record_->setText(row >= 0 && boards_.session(row).recording() ? "Stop recording" : "Record");
}

void BenchPanel::showAddDialog() {
    QDialog dialog(this);
    dialog.setWindowTitle("Add a board");
    auto* form = new QFormLayout(&dialog);
    auto* port = new QLineEdit(&dialog);
    port->setPlaceholderText("/dev/ttyUSB1");
    auto* protocol = new QComboBox(&dialog);
    protocol->addItem("auto");
    for (const std::string& name : protocol::decoderNames())
        protocol->addItem(QString::fromStdString(name));
    auto* baud = new QComboBox(&dialog);
    baud->setEditable(true);
    for (const char* b : {"921600", "460800", "230400", "115200", "57600"}) baud->addItem(b);
    auto* name = new QLineEdit(&dialog);
    name->setPlaceholderText("from the stream where it sends one");
    name->setToolTip(
        "the board's id in the registry: its serial number (1 to 64 of A-Z a-z 0-9 . _ - :)");
    form->addRow("Port", port);
    form->addRow("Protocol", protocol);
    form->addRow("Baud", baud);
    form->addRow("Board id", name);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
    form->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    if (dialog.exec() != QDialog::Accepted) return;
    bool baud_ok = false;
    const int rate = baud->currentText().toInt(&baud_ok);
    if (!baud_ok) {
        status_->setText("not added: baud: '" + baud->currentText() + "' is not a number");
        return;
    }
    addBoard(port->text().trimmed(), protocol->currentText(), name->text().trimmed(), rate);
}

}  // namespace imuwb::views
